#pragma once
// MCTSSS (ours, in the spirit of STAX-RAY's policy of that name; docs/stacked.md, "Policies"):
// a Monte Carlo tree search (UCT) over the push candidates and the candidate pick-and-places,
// on predicted observations as DER-n predicts them: a push's next observation from
// NextObservationModel (lookahead.hpp), a pick-and-place's by removing the picked object's
// pixels (the empty shelf behind, as a push's vacated pixels) and drawing its estimated box
// where it lands. A node's value is the drop of the paper's entropy ĉ of P̂' = min(P̂, P'
// of its parent) from the root's c_t, over c_t. Deterministic: the expansion order's draws are
// keyed by (seed, the observation's key).
#include <cstdint>
#include <memory>

#include "laxray/base/options.hpp"
#include "laxray/policies/pick_place_options.hpp"

namespace laxray {

struct MctsssOptions {
  StackedActions actions = StackedActions::kAll;
  int simulations = 8;       // expansions per decision (each one perception call)
  int depth = 2;             // actions along a simulated path
  double exploration = 0.5;  // UCT's constant c: Q + c sqrt(ln N / n)
  uint64_t seed = 0;
  PickPlaceOptions pick_place;
  StackedPushOptions pushes;
};

// its keys (a scenario's "mctsss" object, docs/options.md)
const OptionTable<MctsssOptions>& mctsss_option_table();

class Perception;
class Policy;
struct PolicyOptions;

// the policy, built by its row of the built-in policies (registry.cpp)
std::unique_ptr<Policy> make_mctsss_policy(Perception& perception, PolicyOptions options);

}  // namespace laxray
