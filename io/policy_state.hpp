#pragma once
// A policy's memory (Policy::save_state, policy.hpp) as JSON, so a robot loop can run one
// decision per process (`laxray plan` keeps it in a state file): an object of number arrays.
// Doubles are written round-trip (nlohmann's shortest exact form), so a restored memory gives
// the same decisions bit for bit.
#include <string>

#include "laxray/io/json_util.hpp"
#include "laxray/policies/policy.hpp"

namespace laxray {

Json policy_state_to_json(const PolicyState& state);
// an object whose values are arrays of numbers; errors name `path` and the key. Which keys a
// policy needs is its own check (Policy::restore_state).
PolicyState policy_state_from_json(const Json& json, const std::string& path);

}  // namespace laxray
