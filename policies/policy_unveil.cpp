// Unveil (our policy, unveil.hpp): the push whose predicted observations reveal the target at
// the largest share of the poses it can still be at, within `unveil.horizon` pushes. The poses
// are the oracle's consistent ones, intersected over the real observations so far. Ties
// (within 1e-9: the prediction sees no difference, e.g. no pose would be seen) go to DAR's area
// reduction on P'_t, then to the first in candidate order. Like DAR, it never covers a partly
// seen target more, and it drops futile pushes. With a perception that has no poses (the FCN)
// every score ties and it decides as DAR does.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "policies/distribution.hpp"
#include "policies/policy_common.hpp"
#include "policies/unveil.hpp"

namespace laxray {

namespace {

class UnveilPolicy : public Policy {
 public:
  UnveilPolicy(Perception& perception, PolicyOptions options)
      : perception_(perception), options_(options) {}
  std::string name() const override { return "unveil"; }

  Decision decide(const Observation& obs, PolicyMemory& memory) override {
    Occupancy occ;
    Decision d = perceive(perception_, obs, memory, true, &occ);
    const CandidateSet set = policy_candidates(obs, memory, options_.candidates,
                                               options_.unveil.clip_depths ? clip_depths : nullptr);
    std::vector<PushAction> cands;
    for (const PushAction& a : set.pushes)
      if (!covers_seen_target_more(set.estimate, *set.estimate.find(a.label), a))
        cands.push_back(a);
    d.candidates = static_cast<int>(cands.size());
    // the possible poses and each push's score over them (all 0 without poses)
    std::vector<double> scores(cands.size(), 0.0);
    const std::shared_ptr<const SilhouetteCache> cache = perception_.silhouettes();
    if (cache && occ.consistent.size() == static_cast<size_t>(cache->grid().size())) {
      const std::vector<int> poses = possible_poses(occ.consistent, memory);
      UnveilSearch search(*cache, options_.candidates, options_.unveil);
      scores = search.scores(obs, poses, cands);
      if (std::getenv("UNVEIL_DEBUG")) {
        std::fprintf(stderr, "S=%zu\n", poses.size());
        for (const ObjectEstimate& o : set.estimate.objects)
          std::fprintf(stderr, " obj %d x [%.3f %.3f] z [%.3f %.3f] u [%d %d]\n", o.label, o.x_min,
                       o.x_max, o.z_front, o.z_back, o.u_min, o.u_max);
        if (set.estimate.target_seen)
          std::fprintf(stderr, " target x [%.3f %.3f] z [%.3f %.3f]\n", set.estimate.target.x_min,
                       set.estimate.target.x_max, set.estimate.target.z_front,
                       set.estimate.target.z_back);
        for (size_t k = 0; k < cands.size(); ++k)
          std::fprintf(stderr, "  %d %+d shift %d score %.4f red %.4f\n", cands[k].label,
                       cands[k].side, cands[k].pixel_shift, scores[k],
                       area_reduction(*set.estimate.find(cands[k].label), cands[k], d.history_after));
      }
    }
    // the best score; ties by area reduction, then candidate order
    const bool hybrid = std::getenv("UNVEIL_HYBRID") && !set.estimate.target_seen;
    double best = -INFINITY, best_reduction = -INFINITY;
    for (size_t k = 0; k < cands.size(); ++k) {
      const PushAction& a = cands[k];
      double reduction = area_reduction(*set.estimate.find(a.label), a, d.history_after);
      double score = scores[k];
      if (hybrid) std::swap(reduction, score);
      if (score > best + 1e-9 || (score >= best - 1e-9 && reduction > best_reduction + 1e-12)) {
        best = std::max(best, score);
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
  // the poses consistent with this and every earlier real observation (restarting from this
  // one when none is), remembered for the next decision
  static std::vector<int> possible_poses(const std::vector<uint8_t>& consistent,
                                         PolicyMemory& memory) {
    std::vector<uint8_t> flags = consistent;
    if (memory.poses.size() == flags.size()) {
      bool any = false;
      for (size_t i = 0; i < flags.size(); ++i) any |= flags[i] && memory.poses[i];
      if (any)
        for (size_t i = 0; i < flags.size(); ++i) flags[i] = flags[i] && memory.poses[i];
    }
    memory.poses = flags;
    std::vector<int> poses;
    for (size_t i = 0; i < flags.size(); ++i)
      if (flags[i]) poses.push_back(static_cast<int>(i));
    return poses;
  }

  Perception& perception_;
  PolicyOptions options_;
};

}  // namespace

std::unique_ptr<Policy> make_unveil_policy(Perception& perception, PolicyOptions options) {
  validate_unveil_options(options.unveil, "unveil");
  return std::make_unique<UnveilPolicy>(perception, options);
}

}  // namespace laxray
