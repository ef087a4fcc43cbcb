// DAR, M-DAR and Gupta-2013: push the object whose move uncovers the most distribution mass.
#include <cmath>

#include "laxray/base/empty_depth_cache.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/policies/gupta.hpp"
#include "laxray/policies/policy_common.hpp"

namespace laxray {

namespace {

class AreaReductionPolicy : public MemoryPolicy {
 public:
  enum class Prior { kTargetShape, kOccludersOnly };
  AreaReductionPolicy(std::string name, Perception& perception, PolicyOptions options, bool history,
                      Prior prior)
      : name_(std::move(name)),
        perception_(perception),
        options_(options),
        history_(history),
        prior_(prior),
        cover_rule_(name_ == "dar" || options_.candidates.baseline_cover_rule) {}
  std::string name() const override { return name_; }

  Decision decide(const Observation& obs) override {
    Decision d;
    if (prior_ == Prior::kTargetShape) {
      d = perceive(perception_, obs, memory_, history_, nullptr, options_.history);
    } else {
      static const std::vector<float> kNone;
      d.p1d = gupta_occupancy(
          obs, options_.gupta,
          options_.gupta.occupancy == "hidden_depth" ? empty_depth_.of(obs) : kNone);
      d.consistent_poses = -1;
      // Gupta-2013's occupancy has no target poses: pose counts do not apply to it, and its
      // minimum stays over its own normalised P(x) (history.values, policies/history.hpp)
      HistoryOptions own = options_.history;
      own.values = HistoryOptions::Values::kDistribution;
      record_history(d, memory_, history_, own);
    }
    const CandidateSet set = policy_candidates(obs, memory_, options_.candidates);
    const SceneEstimate& est = set.estimate;
    const std::vector<PushAction>& cands = set.pushes;
    d.candidates = static_cast<int>(cands.size());
    double best = -INFINITY;
    for (const PushAction& a : cands) {
      const ObjectEstimate& o = *est.find(a.label);
      // never cover a partially revealed target more (only objects in front of it can)
      if (cover_rule_ && covers_seen_target_more(est, o, a)) continue;
      const double score = area_reduction(o, a, d.history_after);
      if (score > best + 1e-12) {
        best = score;
        d.action = a;
        d.has_action = true;
        d.score = score;
      }
    }
    remember_push(memory_, d, est);
    return d;
  }

 private:
  std::string name_;
  Perception& perception_;
  PolicyOptions options_;
  bool history_;
  Prior prior_;
  bool cover_rule_;              // DAR's rule: never cover a partly seen target more
  EmptyDepthCache empty_depth_;  // Gupta-2013's hidden_depth
};

}  // namespace

std::unique_ptr<Policy> make_area_reduction_policy(const std::string& which, Perception& perception,
                                                   PolicyOptions options) {
  using P = AreaReductionPolicy;
  if (which == "dar")
    return std::make_unique<P>("dar", perception, options, true, P::Prior::kTargetShape);
  if (which == "mdar")
    return std::make_unique<P>("mdar", perception, options, false, P::Prior::kTargetShape);
  return std::make_unique<P>("gupta", perception, options, true, P::Prior::kOccludersOnly);
}

}  // namespace laxray
