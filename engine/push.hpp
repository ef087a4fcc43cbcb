#pragma once
// Pushes: translate one object along a direction in the floor plane with exact continuous
// collision. Objects it meets are carried along for the rest of the push (chains of any
// length); the push stops when the chain meets a shelf wall. A chain that meets the target
// carries it like any object (the paper's FOSS, §V) or stops there, per the model's
// target_contact. Objects do not rotate. In a stacked state an object carries everything
// resting on it, objects collide only where their height ranges overlap, and an object sliding
// on a support that does not move stops the push at the support's edge (base/push_chain.hpp;
// docs/stacked.md).
#include <vector>

#include "laxray/engine/scene.hpp"

namespace laxray {

struct PushResult {
  double moved = 0;          // distance actually travelled by the pushed object (m)
  std::vector<int> carried;  // objects that moved, the pushed one first, in contact order
  // kSupportEdge: an object sliding on a support that stayed put reached its edge
  enum class Stop { kCompleted, kWall, kTarget, kSupportEdge } stop = Stop::kCompleted;
};
// "completed" | "wall" | "target" | "support_edge" (traces, the CLI, Python)
const char* push_stop_name(PushResult::Stop stop);

struct ChainPolygons;  // base/push_chain.hpp

// The push physics' view of a state (base/push_chain.hpp): its world footprints into `world`,
// and for a stacked state each object's base height (into `base`), height and support; a flat
// state gets the flat physics (no levels). The view points into the three and the model.
ChainPolygons chain_polygons(const SceneModel& model, const SceneState& state,
                             std::vector<Vec2>& world, std::vector<double>& base);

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
