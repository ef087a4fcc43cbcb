#pragma once
// The simulator's side of the observation boundary: turn a rendered frame into what a robot
// sees (base/observation.hpp).
#include "laxray/base/observation.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/engine/scene.hpp"

namespace laxray {

// the target's shape as the robot knows it (the scene's target must be a centred cuboid)
TargetShape scene_target_shape(const SceneModel& model);

// labels = segmentation ids of the occluders (2 + object index), target pixels moved to the
// target mask; shelf and background become kNoObject
Observation make_observation(const SceneModel& model, const Frame& frame);

// object index behind an observation label (the simulator's side of the mapping), -1 if none
inline int object_of_label(uint8_t label) {
  return label >= kSegObjectBase ? static_cast<int>(label) - kSegObjectBase : -1;
}

}  // namespace laxray
