// DAR and M-DAR: push the object whose move uncovers the most distribution mass (Gupta-2013,
// policy_gupta.cpp, chooses the same way on its own P(x)).
#include "laxray/policies/policy_dar.hpp"

#include <algorithm>
#include <cmath>

#include "laxray/perception/distribution.hpp"
#include "laxray/policies/policy_common.hpp"

namespace laxray {

namespace {

// does `a` push the object of the last push straight back (the same object, the other way)?
bool undoes(const PushAction& a, const PushAttempt& last) {
  return a.label == last.label && a.side == -last.side;
}

// choose_by_area_reduction's choice; with `skip_undo` (M-DAR's candidates.mdar_undo
// next_best) a push that undoes the last one is taken only when no other push is left
void choose_area(const Observation& obs, SearchMemory& memory, const CandidateOptions& options,
                 bool cover_rule, bool skip_undo, Decision& d) {
  // the last push, read before the candidates' futile check clears it
  const bool has_last = memory.has_last;
  const PushAttempt last = memory.last;
  const CandidateSet set = policy_candidates(obs, memory, options);
  const SceneEstimate& est = set.estimate;
  const std::vector<PushAction>& cands = set.pushes;
  d.candidates = static_cast<int>(cands.size());
  const bool last_of_ties = options.area_ties == CandidateOptions::Ties::kLast;
  double best = -INFINITY, best_undo = -INFINITY;
  const PushAction* undo = nullptr;
  for (const PushAction& a : cands) {
    const ObjectEstimate& o = *est.find(a.label);
    // never cover a partially revealed target more (only objects in front of it can)
    if (cover_rule && covers_seen_target_more(est, o, a)) continue;
    const double score = area_reduction(o, a, d.history_after);
    // the undo kept aside: the choice among the others comes first
    if (skip_undo && has_last && undoes(a, last)) {
      if (score > best_undo) {
        best_undo = score;
        undo = &a;
      }
      continue;
    }
    // ties within 1e-12: the first of them, or the last
    if (score > best + 1e-12 || (last_of_ties && score >= best - 1e-12)) {
      best = std::max(best, score);
      d.action = a;
      d.has_action = true;
      d.score = score;
    }
  }
  if (!d.has_action && undo) {
    d.action = *undo;
    d.has_action = true;
    d.score = best_undo;
  }
  remember_push(memory, d, est);
}

}  // namespace

void choose_by_area_reduction(const Observation& obs, SearchMemory& memory,
                              const CandidateOptions& options, bool cover_rule, Decision& d) {
  choose_area(obs, memory, options, cover_rule, false, d);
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
    const bool skip_undo =
        !history_ && options_.candidates.mdar_undo == CandidateOptions::MdarUndo::kNextBest;
    choose_area(obs, memory_, options_.candidates, cover_rule_, skip_undo, d);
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
