// The optimum as a rollout: a privileged replay of the planner's pushes through run_rollout.
#include "laxray/bench/optimal_rollout.hpp"

#include <chrono>

namespace laxray {

namespace {

// Plans from the true scene at its first decision, then hands out the plan's pushes in order.
// Privileged by construction (it holds the scene): bench/ only, never a policy.
class PlanReplay : public Policy {
 public:
  PlanReplay(const Scene& scene, const RolloutConfig& config, const OptimalOptions& options)
      : scene_(scene), config_(config), options_(options) {}
  std::string name() const override { return kOptimalName; }

  void reset() override {
    planned_ = false;
    next_ = 0;
  }
  Decision decide(const Observation& obs) override {
    (void)obs;
    if (!planned_) {
      result_ = plan_optimal(scene_, config_.max_actions, config_.reveal, options_);
      planned_ = true;
    }
    Decision d;
    d.consistent_poses = -1;
    if (next_ < result_.plan.size()) {
      d.has_action = true;
      d.action = result_.plan[next_].action;
      d.kind = result_.plan[next_].kind;
      d.pick_place = result_.plan[next_].pick_place;
      d.score = static_cast<double>(result_.plan.size() - next_);  // pushes left in the plan
      ++next_;
    }
    return d;
  }
  const OptimalResult& result() const { return result_; }
  bool planned() const { return planned_; }

 private:
  const Scene& scene_;
  RolloutConfig config_;
  OptimalOptions options_;
  OptimalResult result_;
  bool planned_ = false;
  size_t next_ = 0;
};

}  // namespace

RolloutResult run_optimal_rollout(const Scene& scene, const RolloutConfig& config,
                                  const OptimalOptions& options, OptimalResult* plan) {
  RolloutConfig noiseless = config;
  noiseless.noise = nullptr;
  noiseless.true_prediction = nullptr;
  noiseless.allow_unseen_labels = true;  // its plan may push objects the camera does not see
  PlanReplay replay(scene, noiseless, options);
  RolloutResult r = run_rollout(scene, replay, noiseless);
  if (!replay.planned()) {
    // revealed from the start: the search has nothing to do (zero pushes)
    OptimalResult zero;
    zero.status = OptimalStatus::kSolved;
    zero.initial_visible_fraction = zero.final_visible_fraction = r.initial_visible_fraction;
    if (plan) *plan = zero;
    return r;
  }
  // a bound plan still reveals (r.success); its termination says it is not proven shortest
  if (replay.result().status != OptimalStatus::kSolved)
    r.termination = optimal_status_name(replay.result().status);
  if (plan) *plan = replay.result();
  return r;
}

}  // namespace laxray
