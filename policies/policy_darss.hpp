#pragma once
// DARSS (ours, in the spirit of STAX-RAY's policy of that name; docs/stacked.md, "Policies"):
// DAR's area reduction on P'_t over the push candidates and the candidate pick-and-places
// (pick_place_candidates.hpp). A pick removes the picked object's mask columns (the mass they
// cover becomes revealable); a place adds the columns of its predicted mask where it lands (the
// mass it would cover counts against). With `actions = pushes` it is DAR (pushes only).
#include <memory>

#include "laxray/base/options.hpp"
#include "laxray/policies/pick_place_options.hpp"

namespace laxray {

struct DarssOptions {
  StackedActions actions = StackedActions::kAll;
  PickPlaceOptions pick_place;
  StackedPushOptions pushes;
};

// its keys (a scenario's "darss" object, docs/options.md)
const OptionTable<DarssOptions>& darss_option_table();

class Perception;
class Policy;
struct PolicyOptions;

// the policy, built by its row of the built-in policies (registry.cpp)
std::unique_ptr<Policy> make_darss_policy(Perception& perception, PolicyOptions options);

}  // namespace laxray
