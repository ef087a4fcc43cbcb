#pragma once
// A rollout: a policy acting on a simulated scene until the target is revealed (at least
// `reveal` of it visible), the action budget is spent, or no candidate push is left. The
// simulator executes each chosen push on the true geometry (hidden objects in the way, and the
// target by default, are carried along: the generator's target_contact), so predicted and
// actual motion can differ; both are recorded.
#include <cstdint>
#include <string>
#include <vector>

#include "laxray/bench/step_counting.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/noise.hpp"
#include "laxray/engine/scene.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/privileged/true_belief.hpp"
#include "laxray/privileged/true_prediction.hpp"

namespace laxray {

struct RolloutConfig {
  int max_actions = kDefaultMaxActions;
  double reveal = kDefaultReveal;  // visible fraction that counts as revealed
  // when the reveal threshold is tested (step_counting.hpp; the default tests every push's new
  // observation, the last allowed push's included)
  StepCounting::Threshold threshold = StepCounting::Threshold::kAfterPush;
  bool keep_frames = false;  // keep each step's images and distributions (for filmstrips)
  // sensor noise on what the policy sees (engine/noise.hpp); null or all zero: none. With noise
  // a chosen mask is mapped to the object most of its pixels truly show (-1: none, no push).
  const NoiseModel* noise = nullptr;
  uint64_t noise_key = 0;  // the rollout's noise stream key (the bench: the scene's seed)
  // DER-n's `der.prediction = simulator` ablation: told the true state before each decision
  // (not owned; null: none)
  SimulatorPrediction* true_prediction = nullptr;
  // belief's `belief.source = simulator` ablation: told the true state before each decision
  TrueBelief* true_belief = nullptr;
  // the optimum's replay only (EnvConfig::allow_unseen_labels): pushes of hidden objects
  bool allow_unseen_labels = false;
};

struct StepRecord {
  ActionKind kind = ActionKind::kPush;
  int object = -1;    // simulator object pushed or picked (the label mapped back)
  PushAction action;  // as the policy chose it (requested distance, blade point)
  // a pick-and-place as the policy chose it, its outcome (EnvStep::outcome) and what the object
  // rests on after it (-1: the floor)
  PickPlaceAction pick_place;
  PickPlaceResult::Outcome outcome = PickPlaceResult::Outcome::kPlaced;
  int support = -1;
  double actual_distance = 0;   // signed distance the object actually moved (m)
  int carried = 0;              // objects that moved, the pushed one included
  double visible_fraction = 0;  // after the push
  double entropy = 0;           // c_t of the decision
  int candidates = 0;
  double decision_seconds = 0;  // timing: not part of the trace hash
  // diagnostics, not part of the trace hash: why the push ended (push_stop_name: "completed",
  // "wall", "target", "support_edge"), the objects of its chain (EnvStep::chain), how many of
  // them the observation the policy decided on did not show, and whether the chain carried the
  // target
  std::string stop;
  std::vector<int> chain;
  int chain_unseen = 0;
  bool target_carried = false;
  std::string reason;  // why a pick-and-place failed (EnvStep::reason); not hashed
};

// images and distributions of one step, for pictures
struct StepFrame {
  std::vector<float> depth;  // (height x width) before the push
  std::vector<uint8_t> rgb;  // (height x width x 3) before the push
  std::vector<double> p1d, history_before, history_after;
  bool has_action = false;
  ActionKind kind = ActionKind::kPush;
  PushAction action;
  PickPlaceAction pick_place;
  // a pick-and-place's picture: the picked object's true world footprint now and where the
  // action puts it, the y of its top at both, and the outcome ("" before the step)
  std::vector<Vec2> pick_footprint, place_footprint;
  double pick_top = 0, place_top = 0;
  std::string outcome;
  double score = 0;  // the decision's score (policy-specific; Decision::score)
};

struct RolloutResult {
  std::string policy;
  bool success = false;
  std::string termination;  // "revealed", "budget", "no_action"
  double initial_visible_fraction = 0, final_visible_fraction = 0;
  std::vector<StepRecord> steps;
  std::vector<StepFrame> frames;  // when keep_frames: one per decision, plus the final view
  double seconds = 0;
  // the mean over the rollout's observations of the paper's IoU of the P_t the policy got: with
  // the FCN against the exact oracle's, with controlled perception errors (the bench's
  // perception_error) the degraded P_t against the perception's own; -1 for the exact oracle
  // without errors (run_bench_rollout sets it). Not part of the trace hash.
  double perception_iou = -1;
};

// the rollout: `policy` stepping an Env (engine/env.hpp) reset to `scene`
RolloutResult run_rollout(const Scene& scene, Policy& policy, const RolloutConfig& config);
// the steps a bench reports for `result` (step_counting.hpp): its actions, less those that moved
// nothing unless counted (a push that moved less than kFutilePushDistance, a pick-and-place that
// failed), plus the final observation when counted
int counted_steps(const RolloutResult& result, const StepCounting& counting);
// the trace's record of one step: the decision and what its push did
StepRecord step_record(const Decision& decision, const EnvStep& step, double decision_seconds);
// the Env a rollout steps (max_actions, reveal, noise, shaded frames with keep_frames)
EnvConfig rollout_env_config(const RolloutConfig& config);

// trace.json contents; `with_timing` false gives the deterministic part (hashed)
Json rollout_to_json(const RolloutResult& result, bool with_timing);
// FNV-1a 64 of the deterministic trace, as 16 hex digits
std::string trace_hash(const RolloutResult& result);

}  // namespace laxray
