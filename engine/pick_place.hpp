#pragma once
// The suction tool's pick-and-place on the true state (docs/stacked.md, "Suction
// pick-and-place"): lift an object with nothing on it, carry it under the top board, set it down
// on the floor or on another object's top face. Checked in this order, and nothing moves when a
// check fails: something rests on the object; the swept volume not seen free in the last
// observation; the landing invalid; the swept volume meeting another object.
#include <memory>
#include <string>
#include <vector>

#include "laxray/base/observation.hpp"
#include "laxray/base/suction.hpp"
#include "laxray/engine/scene.hpp"

namespace laxray {

struct PickPlaceResult {
  enum class Outcome : uint8_t {
    kPlaced,   // the object moved: translated, resting on its new support
    kCovered,  // something rests on the picked object
    kUnseen,   // the swept volume is not in space the last observation saw free
    kBlocked,  // the landing breaks a rule, or the swept volume meets an object
    kMissed,   // (Env, with sensor noise) the picked or support mask shows no object
  } outcome = Outcome::kPlaced;
  std::string reason;  // why it failed, in words ("" when placed)
};
const char* pick_place_outcome_name(PickPlaceResult::Outcome outcome);

// the swept volume of moving `object` by `translation` onto `new_support` (-1: the floor), from
// the true geometry (pick_place_sweep, base/suction.hpp)
std::vector<SweptPiece> true_pick_place_sweep(const SceneModel& model, const SceneState& state,
                                              int object, Vec2 translation, int new_support);

// Pick `object` (not the target) and set it down translated by `translation` (its yaw kept) on
// `new_support` (-1: the floor). `seen` is the last observation, its camera the one that took
// it (the true camera). State is updated in place when the outcome is kPlaced.
PickPlaceResult pick_and_place(const SceneModel& model, SceneState& state, int object,
                               Vec2 translation, int new_support, const Observation& seen);

// pick_and_place's checks that need no observation (nothing on the object, the landing, the swept
// volume against the true geometry), in its order: kPlaced when they all pass. A planner on the
// true state (the optimum) calls it to skip the seen-free test of a move that fails anyway; the
// move itself is still pick_and_place's.
PickPlaceResult pick_place_geometry_check(const SceneModel& model, const SceneState& state,
                                          int object, Vec2 translation, int new_support);

// Many pick-and-places tried from one state against one observation (a planner's): placed()
// is true exactly when pick_and_place places the object (outcome kPlaced), and gives the state
// pick_and_place leaves. The same checks in a cheaper order (those without pixels first: nothing
// on it, the landing, the swept volume against the true geometry; then the seen-free test on the
// prepared observation, base/suction.hpp), with the state's geometry computed once. `state` and
// `seen` must outlive it.
class PickPlaceTrials {
 public:
  PickPlaceTrials(const SceneModel& model, const SceneState& state, const SeenFreeField& seen);
  ~PickPlaceTrials();
  bool placed(int object, Vec2 translation, int new_support, SceneState& out) const;

 private:
  struct Geometry;
  const SceneModel& model_;
  const SceneState& state_;
  const SeenFreeField& seen_;
  std::unique_ptr<const Geometry> geometry_;
};

}  // namespace laxray
