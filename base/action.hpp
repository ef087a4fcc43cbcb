#pragma once
// A push, the one action of the search: what a policy decides from an observation and the
// simulator (or a robot) executes. Shared by policies/ and engine/.
#include <cstdint>

#include "laxray/base/observation.hpp"

namespace laxray {

struct PushAction {
  uint8_t label = kNoObject;  // the pushed object's label in the observation
  int side = 0;  // -1: blade at the mask's left edge (pushes +x); +1: right edge (pushes -x)
  double q_shelf[3] = {0, 0, 0};   // blade start point, shelf frame (m)
  double q_camera[3] = {0, 0, 0};  // the same point in the camera frame (m)
  double distance = 0;             // signed push distance along the shelf's x axis (m)
  int pixel_shift = 0;             // predicted shift of the object's mask in the image (pixels)
};

}  // namespace laxray
