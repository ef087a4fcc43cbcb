// DAR and M-DAR: push the object whose move uncovers the most distribution mass (Gupta-2013,
// policy_gupta.cpp, chooses the same way on its own P(x)).
#include "laxray/policies/policy_dar.hpp"

#include <cmath>

#include "laxray/perception/distribution.hpp"
#include "laxray/policies/policy_common.hpp"

namespace laxray {

void choose_by_area_reduction(const Observation& obs, SearchMemory& memory,
                              const CandidateOptions& options, bool cover_rule, Decision& d) {
  const CandidateSet set = policy_candidates(obs, memory, options);
  const SceneEstimate& est = set.estimate;
  const std::vector<PushAction>& cands = set.pushes;
  d.candidates = static_cast<int>(cands.size());
  double best = -INFINITY;
  for (const PushAction& a : cands) {
    const ObjectEstimate& o = *est.find(a.label);
    // never cover a partially revealed target more (only objects in front of it can)
    if (cover_rule && covers_seen_target_more(est, o, a)) continue;
    const double score = area_reduction(o, a, d.history_after);
    if (score > best + 1e-12) {
      best = score;
      d.action = a;
      d.has_action = true;
      d.score = score;
    }
  }
  remember_push(memory, d, est);
}

namespace {

// DAR (with history) and M-DAR (P'_t = P_t) on the perception's P_t
class AreaReductionPolicy : public MemoryPolicy {
 public:
  AreaReductionPolicy(std::string name, Perception& perception, PolicyOptions options, bool history)
      : MemoryPolicy(perception, options),
        name_(std::move(name)),
        history_(history),
        cover_rule_(name_ == "dar" || options_.candidates.baseline_cover_rule) {}
  std::string name() const override { return name_; }

  Decision decide(const Observation& obs) override {
    Decision d = perceive(perception_, obs, memory_, history_, nullptr, options_.history);
    choose_by_area_reduction(obs, memory_, options_.candidates, cover_rule_, d);
    return d;
  }

 private:
  std::string name_;
  bool history_;
  bool cover_rule_;  // DAR's rule: never cover a partly seen target more
};

}  // namespace

std::unique_ptr<Policy> make_dar_policy(Perception& perception, PolicyOptions options) {
  return std::make_unique<AreaReductionPolicy>("dar", perception, options, true);
}

std::unique_ptr<Policy> make_mdar_policy(Perception& perception, PolicyOptions options) {
  return std::make_unique<AreaReductionPolicy>("mdar", perception, options, false);
}

}  // namespace laxray
