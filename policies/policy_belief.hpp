#pragma once
// Belief (ours, belief.hpp): its options and their table (policy_belief.cpp: the table and the
// class; belief.hpp: the sampler and planner it runs).
#include <cstdint>
#include <memory>
#include <string>

#include "laxray/base/object_prior.hpp"
#include "laxray/base/options.hpp"

namespace laxray {

// How each sample is planned on (belief.hpp): `horizon` pushes deep with a heuristic beyond, or
// an exact shortest-plan search (breadth first over the sample's states, memoised by exact
// positions) with today's heuristic as its fallback when it gives up
enum class BeliefSearch { kHorizon, kExact };

// How a first push is scored over the samples (choose_first_push, belief.hpp): the mean of its
// per-sample pushes to reveal, or the share of samples on which it reveals within the pushes
// left (ties: the mean), which sees a push that wins on most samples but dead-ends on a few
enum class BeliefScore { kMean, kRevealChance };

struct BeliefOptions {
  int samples = 8;         // K shelves sampled per decision, [1, 256]
  int horizon = 2;         // pushes planned on each sample, the first included, [1, 4]
  int hidden_max = 1;      // hidden occluders per sample, drawn uniformly from [0, hidden_max]
  int ray_stride = 2;      // the target's silhouette rays: every ray_stride-th pixel, [1, 8]
  bool half_steps = true;  // the follow-up pushes include half the way to contact
  // the first push may also be any candidate push half as far (policy_belief.cpp)
  bool half_pushes = true;
  // the first push may also be a blade push of a seen object the samples agree on
  // (policy_belief.cpp)
  bool sampled_pushes = true;
  // choose by votes (the share of samples on which a push is fastest; ties: the mean) instead
  // of the mean estimated pushes
  bool vote = false;
  // each sample continues a seen object behind a nearer object beside its mask, by U(0, what
  // the image hides and the prior's largest width allows) on each such side
  // (policies/belief_sample.cpp)
  bool occluded_sides = false;
  // carry each decision's samples to the next as particles: moved by the push chosen, kept where
  // they agree with the new observation, their seen objects re-fitted, topped up with fresh
  // samples (belief.hpp: move_particles, particle_agrees, refit_particles). On by default: on
  // belief_500's 2000 fresh scenes 99.35 % against 98.65 % (21 / 7 scenes, p = 0.013), over four
  // scene sets 29 / 10 (p = 0.003), at 48 ms median and 428 ms p99 per decision at 8 occluders
  // (results/belief_particles.md); `false` plans on fresh draws at every decision
  bool particles = true;
  // exact by default: on Table I's scenes 97.5 % against the horizon's 89.0 %, on 400 fresh
  // ones 98.0 % against 91.0 %, at 51 ms median and 411 ms p99 per decision at 8 occluders
  // (results/belief_exact.md); `horizon` is the earlier search, kept as its ablation
  BeliefSearch search = BeliefSearch::kExact;
  // `mean` by default; `reveal_chance` counts a push's samples that reveal within the budget left
  // (exact_depth less the pushes this policy has taken since reset(): the observation does not
  // say the run's max_actions), its exact search resolving every first push to that depth
  BeliefScore score = BeliefScore::kMean;
  // exact search: pushes searched per sample, the first included ([1, 10]; the paper's budget:
  // the observation does not say how many are spent), and states kept per sample before it
  // gives up and that sample's pushes are scored by the horizon search instead
  int exact_depth = 10;
  int max_states = 20000;
  uint64_t seed = 0;               // base seed of the sample draws
  double depth_tolerance = 0.005;  // m; the oracle's
  int placement_tries = 40;        // positions tried per hidden occluder
  // Not an option of the table below: the run's own. The bench sets it from its protocol
  // (belief_options, bench/bench.hpp): its generator's prior. (The success threshold it plans
  // for is the observation's: Observation::reveal.)
  ObjectPrior prior;  // the hidden occluders' families
};

// the options above that a scenario's "belief" object, laxray.Policy("belief", **options) and
// --set belief.key=value set (docs/options.md)
const OptionTable<BeliefOptions>& belief_option_table();

// the table's ranges and the prior's (errors name `source` and the field)
void validate_belief_options(const BeliefOptions& options, const std::string& source);

class Perception;
class Policy;
struct PolicyOptions;  // policy.hpp, which holds this policy's options as a member

// the policy, built by its row of the built-in policies (registry.cpp)
std::unique_ptr<Policy> make_belief_policy(Perception& perception, PolicyOptions options);

}  // namespace laxray
