#pragma once
// Pushes: translate one object along a direction in the floor plane with exact continuous
// collision. Objects it meets are carried along for the rest of the push (chains of any
// length); the push stops when the chain meets a shelf wall. A chain that meets the target
// carries it like any object (the paper's FOSS, §V) or stops there, per the model's
// target_contact. Objects do not rotate.
#include <vector>

#include "laxray/engine/scene.hpp"

namespace laxray {

struct PushResult {
  double moved = 0;          // distance actually travelled by the pushed object (m)
  std::vector<int> carried;  // objects that moved, the pushed one first, in contact order
  enum class Stop { kCompleted, kWall, kTarget } stop = Stop::kCompleted;
};

// Push object `object` by `distance` (m, >= 0) along unit `direction` in the (x, z) plane.
// Pushing the target itself is an error (no policy pushes it). State is updated in place.
PushResult push_object(const SceneModel& model, SceneState& state, int object, Vec2 direction,
                       double distance);

// The paper's lateral push: signed distance along the shelf's x axis.
inline PushResult push_lateral(const SceneModel& model, SceneState& state, int object,
                               double signed_distance) {
  return push_object(model, state, object, {signed_distance >= 0 ? 1.0 : -1.0, 0.0},
                     signed_distance >= 0 ? signed_distance : -signed_distance);
}

}  // namespace laxray
