#pragma once
// Scan (paper §VI-B; policy_scan.cpp): push everything to one side of the shelf, then to the
// other. No options of its own.
#include <memory>

namespace laxray {

class Perception;
class Policy;
struct PolicyOptions;

// the policy, built by its row of the built-in policies (registry.cpp)
std::unique_ptr<Policy> make_scan_policy(Perception& perception, PolicyOptions options);

}  // namespace laxray
