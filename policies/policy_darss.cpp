// DARSS (policy_darss.hpp): DAR's area reduction over pushes and pick-and-places.
#include "laxray/policies/policy_darss.hpp"

#include <cmath>

#include "laxray/policies/policy_common.hpp"
#include "laxray/policies/stacked_choice.hpp"

namespace laxray {

const OptionTable<DarssOptions>& darss_option_table() {
  using D = DarssOptions;
  static const OptionTable<D> table = [] {
    OptionTable<D> t;
    t.choice("actions", &D::actions,
             {{"all", StackedActions::kAll}, {"pushes", StackedActions::kPushes}},
             "pushes and pick-and-places, or pushes only (the ablation)")
        .include(&D::pick_place, pick_place_option_table())
        .include(&D::pushes, stacked_push_option_table());
    return t;
  }();
  return table;
}

namespace {

// the candidate that scores higher than d's action by more than 1e-12 (the first of equals), if
// any, becomes d's action
void take_best(const std::vector<StackedCandidate>& candidates, Decision& d) {
  double best = d.has_action ? d.score : -INFINITY;
  for (const StackedCandidate& c : candidates) {
    if (!(c.score > best + 1e-12)) continue;
    best = c.score;
    d.has_action = true;
    d.score = c.score;
    d.kind = c.kind;
    if (c.kind == ActionKind::kPush)
      d.action = c.push.action;
    else
      d.pick_place = c.pick_place.action;
  }
}

class DarssPolicy : public StackedPolicy {
 public:
  using StackedPolicy::StackedPolicy;
  std::string name() const override { return "darss"; }

  Decision decide(const Observation& obs) override {
    Decision d = perceive(perception_, obs, memory_, true, nullptr, options_.history);
    const StackedPushOptions& sp = options_.darss.pushes;
    SceneEstimate est;
    if (!sp.levels) {
      // the pushes exactly as DAR chooses them (its cover rule and tie rule included)
      choose_by_area_reduction(obs, memory_, options_.candidates, true, d);
      est = estimate_objects(obs);
    } else {
      // the level-aware pushes, by the same rule: the best area reduction, the first of ties
      const CandidateSet set = policy_candidates(obs, memory_, options_.candidates);
      est = set.estimate;
      const std::vector<StackedPush> pushes =
          stacked_policy_pushes(obs, est, memory_, options_.candidates, sp);
      d.candidates = static_cast<int>(pushes.size());
      take_best(
          scored_pushes(est, pushes, d.history_after, &pick_memory_, options_.darss.pick_place), d);
      remember_push(memory_, d, est);
    }
    int considered = 0;
    pick_memory_.update(est);
    // then the pick-and-places: one is chosen only when strictly better (ties: the push)
    if (options_.darss.actions == StackedActions::kAll)
      take_best(scored_pick_places(obs, est, options_.darss.pick_place, &pick_memory_,
                                   d.history_after, &considered),
                d);
    d.candidates += considered;
    finish_decision(d, est, options_.darss.pick_place);
    return d;
  }
};

}  // namespace

std::unique_ptr<Policy> make_darss_policy(Perception& perception, PolicyOptions options) {
  return std::make_unique<DarssPolicy>(perception, options);
}

}  // namespace laxray
