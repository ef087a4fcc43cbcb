// Unveil (our policy, unveil.hpp). Each push's gain is its score over the possible poses (the
// oracle's consistent poses, intersected over the real observations so far) less the score of
// pushing nothing. The push is chosen by the sweep rule (`unveil.sweep`, our finding from the
// failing rollouts of DAR and DER-n at 8 occluders: pushing objects back and forth moves them
// in front of places the target may be, and against walls, where no blade reaches them):
//   1. at t = 0 the side objects go to is the half of the image with less mass of P'_t (the
//      target is less likely there);
//   2. the best push towards that side with a positive gain;
//   3. else the best push the other way with a positive gain, and that becomes the side;
//   4. else (nothing is predicted to help: the target's way out is blocked) the longest push
//      away from the mass centre of P'_t, to change the arrangement.
// Without the sweep rule, the best gain of all pushes. Ties (within 1e-9) go to DAR's area
// reduction on P'_t, then to the first in candidate order. Like DAR, it never covers a partly
// seen target more, and it drops futile pushes (its own memory, whatever
// candidates.futile_memory says: that option is about the paper's policies). With a perception that
// has no poses (the FCN's distribution is an image), or with `unveil.pose_gain` false, the gain is
// DAR's area reduction on P'_t.
#include "laxray/policies/policy_unveil.hpp"

#include <cmath>

#include "laxray/base/empty_depth_cache.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/policies/policy_common.hpp"
#include "laxray/policies/unveil.hpp"

namespace laxray {

const OptionTable<UnveilOptions>& unveil_option_table() {
  using U = UnveilOptions;
  static const OptionTable<U> table = [] {
    OptionTable<U> t;
    t.integer("horizon", &U::horizon, closed(1, 4), "pushes looked ahead")
        .real("visible", &U::visible, open_closed(0, 1),
              "seen share of a pose's silhouette that counts as revealed")
        .real("object_weight", &U::object_weight, open_range(0, 1),
              "value factor per object in the way")
        .real("discount", &U::discount, open_closed(0, 1), "per step of a predicted sequence")
        .real("depth_tolerance", &U::depth_tolerance, at_least(0), "m; the oracle's")
        .flag("clip_depths", &U::clip_depths,
              "clip an object's estimated back at a seen surface behind it")
        .flag("movable_only", &U::movable_only,
              "pixels of objects with no candidate push count as never uncovered")
        .flag("sweep", &U::sweep, "push objects towards one side while that helps")
        .flag("pose_gain", &U::pose_gain,
              "a push's gain from the pose values (false: DAR's area reduction)");
    return t;
  }();
  return table;
}

void validate_unveil_options(const UnveilOptions& o, const std::string& source) {
  unveil_option_table().validate(o, source);
}

namespace {

class UnveilPolicy : public MemoryPolicy {
 public:
  UnveilPolicy(Perception& perception, PolicyOptions options)
      : MemoryPolicy(perception, std::move(options)) {
    options_.candidates.futile_memory = true;
  }
  std::string name() const override { return "unveil"; }

  Decision decide(const Observation& obs) override {
    Occupancy occ;
    Decision d = perceive(perception_, obs, memory_, true, &occ, options_.history);
    const UnveilOptions& uo = options_.unveil;
    const CandidateSet set = policy_candidates(obs, memory_, options_.candidates,
                                               uo.clip_depths ? clip_depths : nullptr);
    std::vector<PushAction> cands;
    for (const PushAction& a : set.pushes)
      if (!covers_seen_target_more(set.estimate, *set.estimate.find(a.label), a))
        cands.push_back(a);
    d.candidates = static_cast<int>(cands.size());
    // each push's score over the possible poses, and the score of no push (all 0 without poses)
    std::vector<double> scores(cands.size(), 0.0);
    double baseline = 0;
    const std::shared_ptr<const SilhouetteCache> cache = perception_.silhouettes();
    const bool with_poses =
        uo.pose_gain && cache && occ.consistent.size() == static_cast<size_t>(cache->grid().size());
    if (with_poses) {
      const std::vector<int> poses = possible_poses(occ.consistent, memory_);
      UnveilSearch search(*cache, options_.candidates, uo, true, &empty_depth_.of(obs));
      scores = search.scores(obs, poses, cands);
      baseline = search.baseline();
    }
    std::vector<double> gain(cands.size()), reduction(cands.size());
    for (size_t k = 0; k < cands.size(); ++k) {
      reduction[k] = area_reduction(*set.estimate.find(cands[k].label), cands[k], d.history_after);
      gain[k] = with_poses ? scores[k] - baseline : reduction[k];
    }
    // the best gain among pushes towards `side` (0: either) above `min_gain`
    auto towards = [&](size_t k) { return cands[k].distance > 0 ? 1 : -1; };
    auto best_of = [&](int side, double min_gain) {
      int best = -1;
      for (size_t k = 0; k < cands.size(); ++k) {
        if ((side != 0 && towards(k) != side) || gain[k] <= min_gain) continue;
        const size_t b = static_cast<size_t>(best);
        if (best < 0 || gain[k] > gain[b] + 1e-9 ||
            (gain[k] >= gain[b] - 1e-9 && reduction[k] > reduction[b] + 1e-12))
          best = static_cast<int>(k);
      }
      return best;
    };
    int chosen = -1;
    if (uo.sweep && !cands.empty()) {
      if (sweep_ == 0) sweep_ = lighter_side(d.history_after);
      chosen = best_of(sweep_, 1e-9);
      if (chosen < 0) {
        chosen = best_of(-sweep_, 1e-9);
        if (chosen >= 0) sweep_ = -sweep_;
      }
      if (chosen < 0) chosen = longest_away(cands, set.estimate, d.history_after);
    }
    if (chosen < 0) chosen = best_of(0, -INFINITY);
    if (chosen >= 0) {
      d.action = cands[static_cast<size_t>(chosen)];
      d.has_action = true;
      d.score = gain[static_cast<size_t>(chosen)];
    }
    remember_push(memory_, d, set.estimate);
    return d;
  }

 protected:
  void reset_own() override { sweep_ = 0; }
  std::vector<std::string> own_keys() const override { return {"sweep_direction"}; }
  void save_own(PolicyState& s) const override {
    s["sweep_direction"] = {static_cast<double>(sweep_)};
  }
  void restore_own(const PolicyState& s, const std::string& source) override {
    sweep_ = state_integer(s, "sweep_direction", -1, 1, source);
  }

 private:
  // +1 (push right) when the right half of the image holds no more mass of p than the left
  static int lighter_side(const std::vector<double>& p) {
    const size_t W = p.size();
    double left = 0, right = 0;
    for (size_t u = 0; u < W; ++u) (2 * u < W ? left : right) += p[u];
    return right <= left ? +1 : -1;
  }

  // the longest push away from the mass centre of p (any push when none goes away), -1 if none
  static int longest_away(const std::vector<PushAction>& cands, const SceneEstimate& est,
                          const std::vector<double>& p) {
    double centre = 0, mass = 0;
    for (size_t u = 0; u < p.size(); ++u) {
      centre += static_cast<double>(u) * p[u];
      mass += p[u];
    }
    centre = mass > 0 ? centre / mass : 0.5 * static_cast<double>(p.size());
    int best = -1;
    double best_length = -1;
    for (size_t k = 0; k < cands.size(); ++k) {
      const ObjectEstimate& o = *est.find(cands[k].label);
      const int away = 0.5 * (o.u_min + o.u_max) >= centre ? 1 : -1;
      const bool goes_away = (cands[k].distance > 0 ? 1 : -1) == away;
      // pushes away first (a bonus longer than any shelf), then the longest
      const double length = std::abs(cands[k].distance) + (goes_away ? 1e3 : 0.0);
      if (length > best_length + 1e-12) {
        best_length = length;
        best = static_cast<int>(k);
      }
    }
    return best;
  }

  int sweep_ = 0;                // the side objects are pushed to (+1 / -1), once chosen
  EmptyDepthCache empty_depth_;  // the set-up's empty shelf
};

}  // namespace

std::unique_ptr<Policy> make_unveil_policy(Perception& perception, PolicyOptions options) {
  validate_unveil_options(options.unveil, "unveil");
  return std::make_unique<UnveilPolicy>(perception, options);
}

}  // namespace laxray
