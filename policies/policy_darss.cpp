// DARSS (policy_darss.hpp): DAR's area reduction over pushes and pick-and-places.
#include "laxray/policies/policy_darss.hpp"

#include <cmath>

#include "laxray/policies/pick_place_candidates.hpp"
#include "laxray/policies/policy_common.hpp"

namespace laxray {

const OptionTable<DarssOptions>& darss_option_table() {
  using D = DarssOptions;
  static const OptionTable<D> table = [] {
    OptionTable<D> t;
    t.choice("actions", &D::actions,
             {{"all", StackedActions::kAll}, {"pushes", StackedActions::kPushes}},
             "pushes and pick-and-places, or pushes only (the ablation)")
        .include(&D::pick_place, pick_place_option_table());
    return t;
  }();
  return table;
}

namespace {

class DarssPolicy : public MemoryPolicy {
 public:
  using MemoryPolicy::MemoryPolicy;
  std::string name() const override { return "darss"; }

  Decision decide(const Observation& obs) override {
    Decision d = perceive(perception_, obs, memory_, true, nullptr, options_.history);
    // the pushes exactly as DAR chooses them (its cover rule and tie rule included)
    choose_by_area_reduction(obs, memory_, options_.candidates, true, d);
    double best = d.has_action ? d.score : -INFINITY;
    int candidates = d.candidates;
    const SceneEstimate est = estimate_objects(obs);
    pick_memory_.update(est);
    // then the pick-and-places: one is chosen only when strictly better (ties: the push)
    if (options_.darss.actions == StackedActions::kAll) {
      for (const PickPlaceCandidate& c :
           pick_place_candidates(obs, est, options_.darss.pick_place)) {
        if (pick_memory_.is_futile(c.action, est)) continue;
        ++candidates;
        const std::vector<uint8_t> cols = placed_columns(obs, c);
        // DAR's cover rule for places: never onto columns of a partly seen target
        if (est.target_seen && covers_target(cols, est.target)) continue;
        const double score =
            pick_place_area_reduction(*est.find(c.action.label), cols, d.history_after);
        if (score > best + 1e-12) {
          best = score;
          d.kind = ActionKind::kPickPlace;
          d.pick_place = c.action;
          d.has_action = true;
          d.score = score;
        }
      }
    }
    d.candidates = candidates;
    const bool pick = d.has_action && d.kind == ActionKind::kPickPlace;
    // a pick-and-place is no push whose futility the next decision checks
    if (pick) {
      d.action = PushAction{};
      memory_.has_last = false;
    }
    pick_memory_.remember(pick ? &d.pick_place : nullptr, est);
    return d;
  }

 protected:
  void reset_own() override { pick_memory_ = PickPlaceMemory{}; }
  std::vector<std::string> own_keys() const override { return PickPlaceMemory::keys(); }
  void save_own(PolicyState& s) const override { pick_memory_.save(s); }
  void restore_own(const PolicyState& s, const std::string& source) override {
    pick_memory_.restore(s, source);
  }

 private:
  static bool covers_target(const std::vector<uint8_t>& cols, const ObjectEstimate& target) {
    for (int u = target.u_min; u <= target.u_max; ++u)
      if (target.columns[static_cast<size_t>(u)] && cols[static_cast<size_t>(u)]) return true;
    return false;
  }
  PickPlaceMemory pick_memory_;
};

}  // namespace

std::unique_ptr<Policy> make_darss_policy(Perception& perception, PolicyOptions options) {
  return std::make_unique<DarssPolicy>(perception, options);
}

}  // namespace laxray
