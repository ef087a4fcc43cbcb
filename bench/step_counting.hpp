#pragma once
// How a rollout's steps are counted and when its reveal threshold is tested. Table I reports
// the "Average of Steps" of successful rollouts and calls a rollout successful "if at least 90%
// of the target object is revealed within 10 actions" (§VI-B); the text does not say whether
// the observation that ends a rollout is a step, whether a push that moved nothing is one, or
// whether the observation after the budget's last push is tested. The defaults are our reading
// (a step is an executed push, every one of them; each push's new observation is tested); the
// others are named readings (the bench's top-level count_final_observation,
// count_futile_pushes, threshold_check; docs/protocol.md). Counting changes only the steps a
// bench reports, never the rollout or its trace; the threshold test changes which rollouts
// succeed, never their pushes.
namespace laxray {

struct StepCounting {
  // the observation that ends the rollout counts as one more step (steps = observations - 1
  // when false: the pushes)
  bool final_observation = false;
  // a push that moved nothing (the pushed object moved less than kFutilePushDistance) counts
  bool futile_pushes = true;
  // kAfterPush: every push's new observation is tested, the budget's last push's included (a
  // target revealed by the 10th push is a success); kBeforePush: only the observations a
  // decision is made on are tested, so the observation after the budget's last push is not
  enum class Threshold { kAfterPush, kBeforePush } threshold = Threshold::kAfterPush;
};

// m; a push whose object moved less than this moved nothing (rounding aside)
constexpr double kFutilePushDistance = 1e-9;

}  // namespace laxray
