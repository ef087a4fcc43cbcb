#pragma once
// A policy's history as JSON, so a robot loop can run one decision per process (`laxray plan`
// keeps it in a state file). Everything a policy carries from step to step is in PolicyMemory
// (policy.hpp); the policy objects themselves only cache what follows from the set-up. Doubles
// are written round-trip (nlohmann's shortest exact form), so a restored memory gives the same
// decisions bit for bit.
#include <string>

#include "laxray/io/json_util.hpp"
#include "laxray/policies/policy.hpp"

namespace laxray {

Json policy_memory_to_json(const PolicyMemory& memory);
// strict: every field required and checked; errors name `path` and the field
PolicyMemory policy_memory_from_json(const Json& json, const std::string& path);

}  // namespace laxray
