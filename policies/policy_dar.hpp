#pragma once
// DAR and M-DAR (paper §IV-B; policy_dar.cpp): the push that uncovers the most mass of P'_t (of
// P_t for M-DAR, which keeps no history). No options of their own.
#include <memory>

namespace laxray {

class Perception;
class Policy;
struct PolicyOptions;

// the policies, built by their rows of the built-in policies (registry.cpp)
std::unique_ptr<Policy> make_dar_policy(Perception& perception, PolicyOptions options);
std::unique_ptr<Policy> make_mdar_policy(Perception& perception, PolicyOptions options);

}  // namespace laxray
