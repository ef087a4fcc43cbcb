#pragma once
// Random (a baseline of ours, not the paper's): a seeded uniform pick among the pushes DAR
// chooses from (its candidates less those that would cover a partly seen target more), or, with
// `uncovering_only`, among those whose area reduction on P'_t is positive. DAR against it
// measures what DAR's choice among the same candidates is worth. The draw is keyed by (seed, the
// observation's key): the same observation gives the same pick on any thread.
#include <cstdint>
#include <memory>

#include "laxray/base/options.hpp"

namespace laxray {

struct RandomOptions {
  uint64_t seed = 0;
  bool uncovering_only = false;  // only pushes that uncover some mass of P'_t (any when none)
};

// its keys (a scenario's "random" object, laxray.Policy("random", **options), docs/options.md)
const OptionTable<RandomOptions>& random_option_table();

class Perception;
class Policy;
struct PolicyOptions;  // policy.hpp, which holds this policy's options as a member

// the policy, built by its row of the built-in policies (registry.cpp)
std::unique_ptr<Policy> make_random_policy(Perception& perception, PolicyOptions options);

}  // namespace laxray
