#pragma once
// The belief ablation `belief.source = simulator`: the planner's one sample is the true layout
// (every object, seen or hidden, where it is), in place of shelves sampled from the
// observation. It separates belief errors (the samples miss the true layout) from planning
// errors (horizon, candidates, budget). Privileged (it reads hidden state): the bench's ablation
// only, never a policy's default.
#include "laxray/engine/scene.hpp"
#include "laxray/policies/belief.hpp"

namespace laxray {

class TrueBelief : public BeliefSampleSource {
 public:
  explicit TrueBelief(const SceneModel& model) : model_(model) {}
  // the true state behind the observation the next decision sees (the rollout sets it)
  void set_state(const SceneState& state) { state_ = state; }
  std::vector<BeliefSample> samples(const Observation& obs) override;

 private:
  const SceneModel& model_;
  SceneState state_;
};

}  // namespace laxray
