// DER-n: choose the first push of the sequence predicted to leave the lowest entropy of the
// history-encoded distribution n steps ahead. Each push's next observation is predicted by
// translating the object's pixels (predict.hpp) and its distribution by the same perception.
// Beyond the first level the sequence continues greedily: at each predicted observation the
// push with the lowest one-step predicted entropy is taken ("the best action at each level").
// A branch with no candidate left keeps the entropy it reached. Pushes whose predicted entropies
// tie (within 1e-9: the prediction sees no difference) are ranked by DAR's area reduction on
// P'_t (our choice; otherwise DER would push back and forth among equally uninformative moves).
#include <cmath>

#include "policies/distribution.hpp"
#include "policies/policy_common.hpp"
#include "policies/predict.hpp"

namespace laxray {

namespace {

class DerPolicy : public Policy {
 public:
  DerPolicy(Perception& perception, PolicyOptions options)
      : perception_(perception), options_(options) {}
  std::string name() const override { return "der" + std::to_string(options_.horizon); }

  Decision decide(const Observation& obs, PolicyMemory& memory) override {
    Decision d = perceive(perception_, obs, memory, true);
    if (empty_depth_.empty() || !same_setup(obs)) {
      empty_depth_ = empty_shelf_depth(obs.camera, obs.shelf);
      setup_camera_ = obs.camera;
      setup_shelf_ = obs.shelf;
    }
    const CandidateSet set = policy_candidates(obs, memory, options_.candidates);
    const std::vector<PushAction>& cands = set.pushes;
    d.candidates = static_cast<int>(cands.size());
    double best = INFINITY, best_reduction = -INFINITY;
    for (const PushAction& a : cands) {
      const Observation next = predict_after_push(obs, empty_depth_, a);
      std::vector<double> h = history_update(
          d.history_after, perception_.predict(next, PredictMode::kHypothetical).p1d);
      const double score = continue_greedy(next, h, options_.horizon - 1);
      const double reduction = area_reduction(*set.estimate.find(a.label), a, d.history_after);
      if (score < best - 1e-9 || (score <= best + 1e-9 && reduction > best_reduction + 1e-12)) {
        best = std::min(best, score);
        best_reduction = reduction;
        d.action = a;
        d.has_action = true;
        d.score = score;
      }
    }
    remember_push(memory, d, set.estimate);
    return d;
  }

 private:
  // entropy after `levels` more greedy predicted pushes from (obs, history)
  double continue_greedy(const Observation& obs, std::vector<double> history, int levels) {
    Observation current = obs;
    for (int level = 0; level < levels; ++level) {
      const SceneEstimate est = estimate_objects(current);
      const std::vector<PushAction> cands = candidate_pushes(current, est, options_.candidates);
      double best = INFINITY;
      Observation best_obs;
      std::vector<double> best_history;
      for (const PushAction& a : cands) {
        Observation next = predict_after_push(current, empty_depth_, a);
        std::vector<double> h =
            history_update(history, perception_.predict(next, PredictMode::kHypothetical).p1d);
        const double e = entropy(h);
        if (e < best - 1e-12) {
          best = e;
          best_obs = std::move(next);
          best_history = std::move(h);
        }
      }
      if (cands.empty()) break;
      current = std::move(best_obs);
      history = std::move(best_history);
    }
    return entropy(history);
  }

  bool same_setup(const Observation& obs) const {
    return obs.camera == setup_camera_ && obs.shelf == setup_shelf_;
  }

  Perception& perception_;
  PolicyOptions options_;
  std::vector<float> empty_depth_;  // (height x width) empty-shelf depth of the set-up
  Camera setup_camera_;             // the set-up empty_depth_ was computed for
  Shelf setup_shelf_;
};

}  // namespace

std::unique_ptr<Policy> make_der_policy(Perception& perception, PolicyOptions options) {
  return std::make_unique<DerPolicy>(perception, options);
}

}  // namespace laxray
