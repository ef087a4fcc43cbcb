#pragma once
// Search policies (paper §IV-B, baselines §VI-B). A policy decides one push from an
// observation and its own memory; it never sees simulator state.
//
// Tie-breaking, everywhere: candidates are ordered by ascending object label, then left-edge
// blade (pushing +x) before right-edge blade; among equal scores (within 1e-12) the first wins.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "laxray/perception/perception.hpp"
#include "laxray/policies/belief.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/policies/lookahead.hpp"
#include "laxray/policies/unveil.hpp"

namespace laxray {

// the policy's own history, carried from step to step
struct PolicyMemory {
  std::vector<double> history;  // P'_{t-1} (empty before the first step)
  int scan_direction = 0;       // Scan: +1 / -1 once chosen at t = 0
  bool scan_reversed = false;   // Scan: already switched to the second direction
  // Futile pushes: a push after which the pushed object's mask did not move (an unseen object
  // or the hidden target blocked it) is not repeated while that object's mask stays where it
  // was. Observation-only bookkeeping, the same for every policy (our addition: without it
  // every policy would repeat a blocked push until its budget runs out).
  struct Attempt {
    uint8_t label = 0;
    int side = 0;
    int u_min = 0, u_max = 0;  // the object's mask columns when the push failed
  };
  std::vector<Attempt> futile;
  bool has_last = false;
  Attempt last;  // the last push, with its object's mask columns before it
  // Unveil: 1 for each grid pose consistent with every real observation so far (empty before
  // the first step)
  std::vector<uint8_t> poses;
  int sweep_direction = 0;  // Unveil: the side objects are pushed to (+1 / -1), once chosen
};

struct Decision {
  bool has_action = false;
  PushAction action;
  int candidates = 0;                  // candidate pushes considered
  double score = 0;                    // the chosen action's score (policy-specific)
  std::vector<double> p1d;             // P_t
  std::vector<double> history_before;  // P'_{t-1} (empty at t = 0)
  std::vector<double> history_after;   // P'_t
  double entropy = 0;                  // c_t of P'_t
  int consistent_poses = 0;            // of the perception's distribution (-1 when none used)
};

class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string name() const = 0;
  virtual Decision decide(const Observation& obs, PolicyMemory& memory) = 0;
};

struct PolicyOptions {
  CandidateOptions candidates;
  int horizon = 1;       // DER-n's n
  DerOptions der;        // DER-n's objective, lookahead and tie-break (lookahead.hpp)
  UnveilOptions unveil;  // Unveil's horizon and pose values (unveil.hpp)
  BeliefOptions belief;  // Belief's samples and search (belief.hpp)
  // DER-n's model of the next observation; null: predicted from the image (predict.hpp).
  // Not owned. The bench's `der.prediction = simulator` ablation plugs in the simulator.
  NextObservationModel* next_observation = nullptr;
  // Belief's samples; null: drawn from the observation (belief.hpp). Not owned. The bench's
  // `belief.source = simulator` ablation plugs in the true layout.
  BeliefSampleSource* belief_samples = nullptr;
};

// "scan", "gupta", "mdar", "dar", "der" (with options.horizon), "derN" for N >= 1, or
// "unveil" (our policy, unveil.hpp) or "belief" (our belief-space planner, belief.hpp).
// Throws laxray::Error naming the policy when unknown.
std::unique_ptr<Policy> make_policy(const std::string& name, Perception& perception,
                                    PolicyOptions options = {});
// A policy an outside project provides: built once per rollout (or Env loop) from that
// rollout's perception and the run's policy options, like the built-in ones.
using PolicyFactory =
    std::function<std::unique_ptr<Policy>(Perception& perception, const PolicyOptions& options)>;
// Make `name` known to make_policy, and so to the bench (same scenes, same statistics).
// Names: [a-z0-9_], starting with a letter, at most 32 characters, not a built-in name nor
// "der" + digits; laxray::Error naming it otherwise. Registering a name again replaces it.
// Register before running (make_policy may be called from many threads; registration locks).
void register_policy(const std::string& name, PolicyFactory factory);
// forget a registered policy; false when it was not registered
bool unregister_policy(const std::string& name);
// the registered names, sorted
std::vector<std::string> registered_policies();
// the registered policy `name` built for `perception`, or null when none is registered
std::unique_ptr<Policy> make_registered_policy(const std::string& name, Perception& perception,
                                               const PolicyOptions& options);

// the canonical name of a policy request ("der" with horizon 2 -> "der2")
std::string canonical_policy_name(const std::string& name, int horizon);

// DAR's score of one push on a 1D distribution: sum_x I_o(x) P(x) before minus after the mask
// moves by the action's pixel shift (positive = the push uncovers mass)
double area_reduction(const ObjectEstimate& object, const PushAction& action,
                      const std::vector<double>& p);

}  // namespace laxray
