// Scan: push everything to one side of the shelf, then to the other. The first side is the
// less-occluded half of the image at t = 0 (fewer object pixels); within a side, the push that
// moves its object farthest goes first. Scan ignores the distribution; it is computed for the
// record only.
#include <cmath>

#include "laxray/policies/policy_common.hpp"

namespace laxray {

namespace {

class ScanPolicy : public Policy {
 public:
  ScanPolicy(Perception& perception, PolicyOptions options)
      : perception_(perception), options_(options) {}
  std::string name() const override { return "scan"; }

  Decision decide(const Observation& obs, PolicyMemory& memory) override {
    Decision d = perceive(perception_, obs, memory, true);
    if (memory.scan_direction == 0) memory.scan_direction = less_occluded_side(obs);
    const CandidateSet set = policy_candidates(obs, memory, options_.candidates);
    const std::vector<PushAction>& cands = set.pushes;
    d.candidates = static_cast<int>(cands.size());
    for (int pass = 0; pass < 2 && !d.has_action; ++pass) {
      for (const PushAction& a : cands)
        if ((a.distance > 0 ? 1 : -1) == memory.scan_direction &&
            (!d.has_action || std::abs(a.distance) > std::abs(d.action.distance) + 1e-12)) {
          d.action = a;
          d.has_action = true;
          d.score = std::abs(a.distance);
        }
      // nothing left this way: switch to the other side, once
      if (!d.has_action && !memory.scan_reversed) {
        memory.scan_direction = -memory.scan_direction;
        memory.scan_reversed = true;
      } else {
        break;
      }
    }
    remember_push(memory, d, set.estimate);
    return d;
  }

 private:
  // +1 (push right) when the right half shows fewer object pixels than the left
  static int less_occluded_side(const Observation& obs) {
    const int W = obs.width();
    long left = 0, right = 0;
    for (size_t i = 0; i < obs.pixels(); ++i)
      if (obs.labels[i] != kNoObject) (static_cast<int>(i % W) < W / 2 ? left : right) += 1;
    return right <= left ? +1 : -1;
  }

  Perception& perception_;
  PolicyOptions options_;
};

}  // namespace

std::unique_ptr<Policy> make_scan_policy(Perception& perception, PolicyOptions options) {
  return std::make_unique<ScanPolicy>(perception, options);
}

}  // namespace laxray
