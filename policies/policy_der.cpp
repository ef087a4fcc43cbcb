// DER-n (paper §IV-B): choose the push that is predicted to produce the smallest entropy
// ĉ(t+n) of the history-encoded distribution n steps ahead, assuming the best pushes after it
// (lookahead.hpp: the tree of n-push sequences, the paper's unnormalised entropy, no restart on
// predicted observations). First pushes whose ĉ(t+n) tie (within 1e-9: the prediction sees no
// difference) are ranked by DAR's area reduction on P'_t (our choice, `der.tie_break`). Like
// DAR, DER-n never covers a partly seen target more (our choice, `der.cover_rule`).
#include <cmath>

#include "laxray/perception/distribution.hpp"
#include "laxray/policies/lookahead.hpp"
#include "laxray/policies/policy_common.hpp"

namespace laxray {

namespace {

class DerPolicy : public MemoryPolicy {
 public:
  DerPolicy(Perception& perception, PolicyOptions options)
      : perception_(perception), options_(options) {}
  std::string name() const override { return "der" + std::to_string(options_.horizon); }

  Decision decide(const Observation& obs) override {
    Occupancy occ;
    Decision d = perceive(perception_, obs, memory_, true, &occ, options_.history);
    const CandidateSet set = policy_candidates(obs, memory_, options_.candidates);
    std::vector<PushAction> cands;
    for (const PushAction& a : set.pushes)
      if (options_.der.cover_rule == DerOptions::CoverRule::kNone ||
          !covers_seen_target_more(set.estimate, *set.estimate.find(a.label), a))
        cands.push_back(a);
    d.candidates = static_cast<int>(cands.size());
    NextObservationModel& model =
        options_.next_observation ? *options_.next_observation : image_prediction_;
    Lookahead lookahead(perception_, model, options_.candidates, options_.der);
    const std::vector<double> scores =
        lookahead.scores(obs, occ, cands, d.history_after, options_.horizon);
    const bool by_area = options_.der.tie_break == DerOptions::TieBreak::kAreaReduction;
    double best = INFINITY, best_reduction = -INFINITY;
    for (size_t k = 0; k < cands.size(); ++k) {
      const PushAction& a = cands[k];
      const double score = scores[k];
      const double reduction =
          by_area ? area_reduction(*set.estimate.find(a.label), a, d.history_after) : 0.0;
      if (score < best - 1e-9 || (score <= best + 1e-9 && reduction > best_reduction + 1e-12)) {
        best = std::min(best, score);
        best_reduction = reduction;
        d.action = a;
        d.has_action = true;
        d.score = score;
      }
    }
    remember_push(memory_, d, set.estimate);
    return d;
  }

 private:
  Perception& perception_;
  PolicyOptions options_;
  ImagePrediction image_prediction_;  // the paper's prediction, unless options say otherwise
};

}  // namespace

std::unique_ptr<Policy> make_der_policy(Perception& perception, PolicyOptions options) {
  return std::make_unique<DerPolicy>(perception, options);
}

}  // namespace laxray
