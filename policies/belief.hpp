#pragma once
// Belief (our policy, beyond the paper): plan in belief space by determinised search. Each
// decision samples K whole shelves consistent with the observation and plans on each with the
// engine's own push physics (base/push_chain.hpp), then takes the push that is expected to
// reveal the target in the fewest pushes over the samples.
//
// A sample (BeliefSample), from observations only:
//   - the target at one of the poses it can be at: the oracle's consistent grid poses,
//     intersected with those of every earlier real observation (as Unveil), drawn uniformly
//     (the oracle's distribution weighs each consistent pose equally); with a perception that
//     has no poses (the FCN), every grid pose weighted by the mean of P_t over its silhouette;
//   - each seen object as a prism whose front is the seen surface: a cuboid when the seen front
//     is flat, else a cylinder (a regular n-gon) whose radius is half the seen width; a cuboid
//     extends back as far as it is wide (the paper's assumption), clipped at a seen surface behind
//     it (Unveil's clip_depths); where it would overlap the sampled target or another object
//     its back is squashed towards its front;
//   - 0 .. hidden_max hidden occluders drawn from the generator's size prior at uniform positions
//     where they would be unseen: every pixel of the prism alone lies behind the observed depth
//     less the oracle's tolerance (so the sample renders to the observed depth and labels), not
//     overlapping anything.
// Draws are keyed by (seed, the observation's key (lookahead.hpp), sample index): the same
// observation gives the same samples on any thread.
//
// Planning on a sample: the push's value is the fewest pushes, itself included, after which at
// least `reveal` of the target's silhouette is seen (its rays sampled every ray_stride pixels,
// cast against the sample's prisms), searched over the sample's blade pushes (the optimum's
// edge pushes, base/push_chain.hpp) up to `horizon` pushes in all. A sequence that has not
// revealed the target by then counts its length plus the fewest objects still in front that
// must move away (greedily, the object blocking the most rays first): each needs at least one
// push. A push's score is the mean over the samples (lower is better); ties go to the larger mean
// visible fraction after it, then to candidate order. With `vote`, the push fastest on the most
// samples wins instead, ties to the mean. With `score = reveal_chance`, the push that reveals
// within the pushes left on the most samples wins, ties to the mean: a push cheap on most samples
// but a dead end on a few loses to one that reveals on all.
#include <cstdint>
#include <string>
#include <vector>

#include "laxray/base/action.hpp"
#include "laxray/base/geometry.hpp"
#include "laxray/base/object_prior.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/base/options.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/perception/pose_grid.hpp"
#include "laxray/policies/policy_belief.hpp"

namespace laxray {

// One hypothesised shelf: every object as a world footprint (flat, CCW) and a height.
struct BeliefSample {
  std::vector<Vec2> world;       // (total vertices)
  std::vector<uint32_t> offset;  // (objects) first vertex
  std::vector<uint32_t> count;   // (objects) vertices
  std::vector<double> height;    // (objects) m
  std::vector<uint8_t> label;    // (objects) observation label; kNoObject: hidden or target
  int target = -1;               // object index of the target
  int pose = -1;                 // the target's grid pose
  int hidden = 0;                // hidden occluders in the sample
  size_t object_count() const { return offset.size(); }
  PolygonView polygon(size_t i) const { return {world.data() + offset[i], count[i]}; }
  int object_of_label(uint8_t label) const;  // -1 when absent
};

// Where a decision's samples come from, when not from the observation (sample_shelves): the
// bench's privileged ablation `belief.source = simulator` plugs in the true layout
// (privileged/true_belief.hpp) to separate belief errors from planning errors. Never a policy's
// default.
class BeliefSampleSource {
 public:
  virtual ~BeliefSampleSource() = default;
  virtual std::vector<BeliefSample> samples(const Observation& obs) = 0;
};

// The samples of one decision. `pose_weights` (grid size) weighs the target's poses (0: not
// possible); `est` holds the observation's object estimates (clip_depths applied by the caller
// if wanted). Fewer than options.samples come back when a drawn pose leaves no room.
// Draws `first` .. options.samples - 1 only with `first` > 0: the particles' refill, where S
// particles survived, takes this observation's draws S .. K - 1, so that the particles replace
// the first S of today's draws.
std::vector<BeliefSample> sample_shelves(const Observation& obs, const SceneEstimate& est,
                                         const SilhouetteCache& cache,
                                         const std::vector<double>& pose_weights,
                                         const BeliefOptions& options, int first = 0);

// Belief's particles (`belief.particles`, policies/belief_particles.cpp): the samples of the last
// decision carried to the next one. Each is moved by the push the policy chose, with the engine's
// push physics (push_chain, the target carried like any object, as the planner's), then kept only
// where it agrees with the new observation (particle_agrees), its seen objects re-fitted from the
// new observation (refit_particles, belief_sample.cpp); the samples the survivors fall short of
// options.samples are today's draws of the new observation (sample_shelves from index S).
//
// Move every particle by `push` inside the shelf (the observation it was chosen on gives the
// shelf). A particle without the pushed label is dropped; one whose target the push carried gets
// pose -1 (its target is off the pose grid, so particle_agrees drops it).
void move_particles(std::vector<BeliefSample>& particles, const Observation& obs,
                    const PushAction& push);

// Does a moved particle agree with the new observation `obs`, within the oracle's depth
// `tolerance`? Its target must sit at a pose of weight > 0 (the oracle's consistent poses,
// intersected over the real observations); every unlabelled object (a hidden occluder) must be
// unseen (prism_hidden); and every labelled object, rendered alone, may lie in front of the
// observed depth, less the tolerance, on pixels of another label in at most
// kParticleEdgeColumns image columns (the fits' silhouettes are the back-projected pixel centres,
// so their edges may stand a pixel off the mask).
constexpr int kParticleEdgeColumns = 4;
bool particle_agrees(const Observation& obs, const BeliefSample& particle,
                     const std::vector<double>& pose_weights, double tolerance);

// The survivors rebuilt on the new observation: the seen objects are the new observation's fits
// (as sample_shelves makes them, without the occluded_sides widening), squashed off the
// particle's target (a particle whose target they cannot clear is dropped); the particle's target
// stays; its unlabelled objects, and labelled ones the observation no longer shows, stay as hidden
// objects, a seen fit squashed back off each; a hidden object that still overlaps a fit after
// that is the object the observation now shows, and is removed.
std::vector<BeliefSample> refit_particles(const Observation& obs, const SceneEstimate& est,
                                          const std::vector<BeliefSample>& survivors);

// The particles as numbers (a policy's state, policy.hpp), and back: strict, errors name `source`
// and the field.
std::vector<double> particles_to_numbers(const std::vector<BeliefSample>& particles);
std::vector<BeliefSample> particles_from_numbers(const std::vector<double>& numbers,
                                                 const std::string& source);

// Is the prism (world footprint, height) unseen in `obs`: every pixel it covers alone lies at
// or behind the observed depth less `tolerance` (or where the depth is missing)?
bool prism_hidden(const Observation& obs, PolygonView footprint, double height, double tolerance);

// the target's visible fraction in a sample, from rays through every stride-th pixel of its
// silhouette (the fraction of those the target's prism is the first to meet)
double sample_visible_fraction(const Observation& obs, const BeliefSample& sample, int stride);

// The planner on a set of samples: each push's score (the mean estimated pushes to reveal) and
// the mean visible fraction right after it. Not thread-safe; one per decision.
class BeliefPlanner {
 public:
  BeliefPlanner(const Observation& obs, const BeliefOptions& options, double blade_thickness,
                double min_push_distance, bool blade_margin);
  struct Scores {
    std::vector<double> pushes;   // (first) mean estimated pushes to reveal, lower is better
    std::vector<double> visible;  // (first) mean visible fraction after the push
    std::vector<double> votes;    // (first) share of the samples on which the push is fastest
    // (samples x first, sample-major) each sample's pushes to reveal: exact, or a lower bound
    // where the search was capped or found no plan within its depth
    std::vector<double> values;
  };
  // `budget`: the pushes left, for `score = reveal_chance` (its exact search goes no deeper than
  // min(exact_depth, budget) and resolves every first push, not only the sample's fastest)
  Scores score(const std::vector<BeliefSample>& samples, const std::vector<PushAction>& first,
               int budget = 10);
  long evaluations() const { return evaluations_; }
  // the exact search's states kept, and the samples on which it gave up, over this planner's calls
  long exact_states() const { return exact_states_; }
  long exact_fallbacks() const { return exact_fallbacks_; }

 private:
  const Observation& obs_;
  BeliefOptions options_;
  double blade_ = 0.01, min_push_ = 0.01;
  bool blade_margin_ = false;
  long evaluations_ = 0;
  long exact_states_ = 0, exact_fallbacks_ = 0;
};

// The first push chosen from a decision's scores (an index into `first`). `mean` (and `vote`):
// the lowest mean pushes (with `vote` the most votes first, ties to the mean), ties to the larger
// mean visible fraction, then candidate order. `reveal_chance`: the largest share of samples whose
// value is at most `budget`, ties to the mean, then as `mean`.
int choose_first_push(const BeliefPlanner::Scores& scores, const BeliefOptions& options,
                      int budget);

// the share of the samples on which first push `k` reveals within `budget` pushes
double reveal_share(const BeliefPlanner::Scores& scores, size_t k, int budget);

}  // namespace laxray
