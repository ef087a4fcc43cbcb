// Random (policy_random.hpp): its option table, and the policy: a seeded pick among DAR's
// candidates.
#include "laxray/policies/policy_random.hpp"

#include "laxray/base/rng.hpp"
#include "laxray/policies/lookahead.hpp"
#include "laxray/policies/policy_common.hpp"

namespace laxray {

const OptionTable<RandomOptions>& random_option_table() {
  static const OptionTable<RandomOptions> table = [] {
    OptionTable<RandomOptions> t;
    t.seed("seed", &RandomOptions::seed, "base seed of the picks (keyed by the observation)")
        .flag("uncovering_only", &RandomOptions::uncovering_only,
              "pick among the pushes that uncover some mass of P'_t (any when none does)");
    return t;
  }();
  return table;
}

namespace {

class RandomPolicy : public MemoryPolicy {
 public:
  using MemoryPolicy::MemoryPolicy;
  std::string name() const override { return "random"; }

  Decision decide(const Observation& obs) override {
    Decision d = perceive(perception_, obs, memory_, true, nullptr, options_.history);
    const CandidateSet set = policy_candidates(obs, memory_, options_.candidates);
    std::vector<PushAction> cands, uncovering;
    for (const PushAction& a : set.pushes) {
      const ObjectEstimate& o = *set.estimate.find(a.label);
      if (covers_seen_target_more(set.estimate, o, a)) continue;
      cands.push_back(a);
      if (area_reduction(o, a, d.history_after) > 1e-12) uncovering.push_back(a);
    }
    const std::vector<PushAction>& pool =
        options_.random.uncovering_only && !uncovering.empty() ? uncovering : cands;
    d.candidates = static_cast<int>(cands.size());
    if (!pool.empty()) {
      const ObservationKey key = observation_key(obs);
      Rng rng(stream_key(options_.random.seed, {key.a, key.b}));
      const size_t k =
          static_cast<size_t>(rng.uniform_int(0, static_cast<int64_t>(pool.size()) - 1));
      d.action = pool[k];
      d.has_action = true;
      d.score = static_cast<double>(pool.size());  // the pushes it picked from
    }
    remember_push(memory_, d, set.estimate);
    return d;
  }
};

}  // namespace

std::unique_ptr<Policy> make_random_policy(Perception& perception, PolicyOptions options) {
  return std::make_unique<RandomPolicy>(perception, options);
}

}  // namespace laxray
