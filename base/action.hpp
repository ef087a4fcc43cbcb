#pragma once
// The actions of the search: what a policy decides from an observation and the simulator (or a
// robot) executes. The paper's one action is a lateral blade push; the suction tool adds a
// pick-and-place (docs/stacked.md). Shared by policies/ and engine/.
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

// The suction tool's pick-and-place: lift the object `label` shows, translate it by (dx, dz) in
// the floor plane (its yaw kept; a translation, because the object's origin is hidden state that
// a policy only estimates) and set it down on the object `onto` shows (kNoObject: the floor).
struct PickPlaceAction {
  uint8_t label = kNoObject;  // the picked object's label in the observation
  double dx = 0, dz = 0;      // translation along the shelf's x and z axes (m)
  uint8_t onto = kNoObject;   // the new support's label; kNoObject: the floor
};

// A policy's action: a push or a pick-and-place, by its kind
enum class ActionKind : uint8_t { kPush, kPickPlace };
struct Action {
  ActionKind kind = ActionKind::kPush;
  PushAction push;             // when kind is kPush
  PickPlaceAction pick_place;  // when kind is kPickPlace
};
inline Action push_action(const PushAction& push) {
  Action a;
  a.push = push;
  return a;
}
inline Action pick_place_action(const PickPlaceAction& pick_place) {
  Action a;
  a.kind = ActionKind::kPickPlace;
  a.pick_place = pick_place;
  return a;
}

}  // namespace laxray
