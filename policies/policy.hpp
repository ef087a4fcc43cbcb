#pragma once
// Search policies (paper §IV-B, baselines §VI-B). A policy decides one action (a push, or in
// stacked scenes a pick-and-place) from an observation and its own memory; it never sees
// simulator state.
//
// Tie-breaking, everywhere: candidates are ordered by ascending object label, then left-edge
// blade (pushing +x) before right-edge blade; among equal scores (within 1e-12) the first wins.
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "laxray/base/action.hpp"
#include "laxray/base/options.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/policies/belief.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/policies/history.hpp"
#include "laxray/policies/lookahead.hpp"
#include "laxray/policies/policy_darss.hpp"
#include "laxray/policies/policy_gupta.hpp"
#include "laxray/policies/policy_mctsss.hpp"
#include "laxray/policies/policy_random.hpp"
#include "laxray/policies/unveil.hpp"

namespace laxray {

// What a policy carries from one decision to the next, as named arrays of numbers (integers are
// exact in a double): `laxray plan` keeps it in its state file between processes, and restoring
// it gives the same decisions bit for bit.
using PolicyState = std::map<std::string, std::vector<double>>;

struct Decision {
  bool has_action = false;
  // the action's kind: a push (`action`, every paper policy's) or a pick-and-place
  // (`pick_place`, docs/stacked.md)
  ActionKind kind = ActionKind::kPush;
  PushAction action;
  PickPlaceAction pick_place;
  int candidates = 0;                  // candidate pushes considered
  double score = 0;                    // the chosen action's score (policy-specific)
  std::vector<double> p1d;             // P_t
  std::vector<double> history_before;  // P'_{t-1} (empty at t = 0)
  std::vector<double> history_after;   // P'_t
  double entropy = 0;                  // c_t of P'_t
  int consistent_poses = 0;            // of the perception's distribution (-1 when none used)
  // the target poses P_t is spread over (Occupancy::consistent's flags: the best-explaining
  // ones when none is exactly consistent); 0 for a perception without poses (the FCN)
  int distribution_poses = 0;
  // the chosen action, tagged by its kind (what Env::step(const Action&) executes)
  Action chosen() const {
    return kind == ActionKind::kPickPlace ? pick_place_action(pick_place) : push_action(action);
  }
};

// A policy owns its memory of one search (search_memory.hpp holds the paper's policies' part):
// reset() starts a new search, decide() moves it on.
class Policy {
 public:
  virtual ~Policy() = default;
  virtual std::string name() const = 0;
  // forget everything carried from earlier decisions (a new episode)
  virtual void reset() = 0;
  // one push from one observation; the memory moves on
  virtual Decision decide(const Observation& obs) = 0;
  // the memory, and back (default: a policy that keeps none). restore_state is strict: every key
  // the policy writes is required, every other key refused (errors name `source` and the key).
  virtual PolicyState save_state() const { return {}; }
  virtual void restore_state(const PolicyState& state, const std::string& source);
};

// Every built-in policy's options: one value member per option section (option_sections.hpp:
// the shared ones, and each policy's own, given in its row of the built-in policies,
// registry.cpp). Values, not a map from section names to type-erased options: every rollout's
// policy holds its own copy, reads it with no lookup or cast, and a C++ caller's
// `options.belief.samples = 16` is checked by the compiler.
struct PolicyOptions {
  CandidateOptions candidates;
  int horizon = 1;         // DER-n's n
  DerOptions der;          // DER-n's objective, lookahead and tie-break (policy_der.hpp)
  UnveilOptions unveil;    // Unveil's horizon and pose values (policy_unveil.hpp)
  BeliefOptions belief;    // Belief's samples and search (policy_belief.hpp)
  RandomOptions random;    // the random baseline's seed (policy_random.hpp)
  GuptaOptions gupta;      // Gupta-2013's occupancy reading (policy_gupta.hpp)
  DarssOptions darss;      // DARSS's actions and pick-and-places (policy_darss.hpp)
  MctsssOptions mctsss;    // MCTSSS's search (policy_mctsss.hpp)
  HistoryOptions history;  // how P'_t is kept (history.hpp), every policy that keeps it
  // DER-n's model of the next observation; null: predicted from the image (predict.hpp).
  // Not owned. The bench's `der.prediction = simulator` ablation plugs in the simulator.
  NextObservationModel* next_observation = nullptr;
  // Belief's samples; null: drawn from the observation (belief.hpp). Not owned. The bench's
  // `belief.source = simulator` ablation plugs in the true layout.
  BeliefSampleSource* belief_samples = nullptr;
};

// A built-in policy (built_in_policies(), registry.cpp), "der" (with options.horizon) or
// "derN" for N in [1, 10], or a registered one. Throws laxray::Error naming the policy when
// unknown (and for "optimal": the bench's search on the true state, not a policy).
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

// The built-in policies, one row each (registry.cpp: with its own option section): what the CLI's
// help, laxray.policies(), make_policy, the bench and docs/policies.md read. Adding a policy is
// its files plus one row (and, with options, a PolicyOptions member; docs/architecture.md).
struct PolicyInfo {
  std::string name;     // "der" stands for der1 .. der10
  std::string summary;  // one line
  // the option sections it reads, from their registry (option_sections.hpp): the every-policy
  // ones (candidates, history), then those that name it; the optimum's: optimal
  std::vector<std::string> sections;
  // the bench's own search on the true state (the optimum): no Policy, bench only
  bool privileged = false;
  std::function<std::unique_ptr<Policy>(Perception&, const PolicyOptions&)> make;
};
const std::vector<PolicyInfo>& built_in_policies();
// the built-in row of `name` ("derN" -> "der"), or null
const PolicyInfo* built_in_policy(const std::string& name);
// the names the bench accepts: the built-in table's rows in its order (`der` as der1, der2,
// der3), then the registered ones; `laxray policies` (docs/policies.md) prints the table
std::vector<std::string> policy_names();
// "scan, gupta, ..., derN, ..." for help texts and errors
std::string policy_names_text();

// The table over PolicyOptions of a policy section of the registry (option_sections.hpp;
// laxray::Error listing them otherwise)
const OptionTable<PolicyOptions>& policy_option_table(const std::string& section);
// set `key` = `value` for policy `name`: looked up in its own sections, then in "history" and
// "candidates";
// laxray::Error naming the policy and the key otherwise
void set_policy_option(const std::string& name, PolicyOptions& options, const std::string& key,
                       const OptionValue& value, const std::string& source);
// the spec of a policy's option `key` (as set_policy_option finds it)
const OptionSpec& policy_option_spec(const std::string& name, const std::string& key,
                                     const std::string& source);
// the registered policy `name` built for `perception`, or null when none is registered
std::unique_ptr<Policy> make_registered_policy(const std::string& name, Perception& perception,
                                               const PolicyOptions& options);

// the canonical name of a policy request ("der" with horizon 2 -> "der2")
std::string canonical_policy_name(const std::string& name, int horizon);

}  // namespace laxray
