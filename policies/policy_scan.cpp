// Scan: push everything to one side of the shelf, then to the other. The first side is the
// less-occluded half of the image at t = 0 (fewer object pixels); within a side, the push that
// moves its object farthest goes first. Scan ignores the distribution; it is computed for the
// record only.
#include "laxray/policies/policy_scan.hpp"

#include <cmath>

#include "laxray/policies/policy_common.hpp"

namespace laxray {

namespace {

class ScanPolicy : public MemoryPolicy {
 public:
  using MemoryPolicy::MemoryPolicy;
  std::string name() const override { return "scan"; }

  Decision decide(const Observation& obs) override {
    Decision d = perceive(perception_, obs, memory_, true, nullptr, options_.history);
    // ties (candidates.scan_ties): the first in candidate order (+x first) or the last
    const bool last_of_ties = options_.candidates.scan_ties == CandidateOptions::Ties::kLast;
    if (direction_ == 0) direction_ = less_occluded_side(obs, last_of_ties);
    const CandidateSet set = policy_candidates(obs, memory_, options_.candidates);
    const std::vector<PushAction>& cands = set.pushes;
    d.candidates = static_cast<int>(cands.size());
    for (int pass = 0; pass < 2 && !d.has_action; ++pass) {
      for (const PushAction& a : cands)
        if ((a.distance > 0 ? 1 : -1) == direction_ &&
            (!d.has_action || std::abs(a.distance) > std::abs(d.action.distance) + 1e-12 ||
             (last_of_ties && std::abs(a.distance) >= std::abs(d.action.distance) - 1e-12))) {
          d.action = a;
          d.has_action = true;
          d.score = std::abs(a.distance);
        }
      // nothing left this way: switch to the other side, once
      if (!d.has_action && !reversed_) {
        direction_ = -direction_;
        reversed_ = true;
      } else {
        break;
      }
    }
    remember_push(memory_, d, set.estimate);
    return d;
  }

 protected:
  void reset_own() override {
    direction_ = 0;
    reversed_ = false;
  }
  std::vector<std::string> own_keys() const override { return {"scan_direction", "scan_reversed"}; }
  void save_own(PolicyState& s) const override {
    s["scan_direction"] = {static_cast<double>(direction_)};
    s["scan_reversed"] = {reversed_ ? 1.0 : 0.0};
  }
  void restore_own(const PolicyState& s, const std::string& source) override {
    direction_ = state_integer(s, "scan_direction", -1, 1, source);
    reversed_ = state_integer(s, "scan_reversed", 0, 1, source) == 1;
  }

 private:
  // +1 (push right) when the right half shows fewer object pixels than the left; as many:
  // +1, or -1 with `last_of_ties`
  static int less_occluded_side(const Observation& obs, bool last_of_ties) {
    const int W = obs.width();
    long left = 0, right = 0;
    for (size_t i = 0; i < obs.pixels(); ++i)
      if (obs.labels[i] != kNoObject) (static_cast<int>(i % W) < W / 2 ? left : right) += 1;
    if (right == left) return last_of_ties ? -1 : +1;
    return right < left ? +1 : -1;
  }

  int direction_ = 0;      // +1 / -1 once chosen at t = 0
  bool reversed_ = false;  // already switched to the second direction
};

}  // namespace

std::unique_ptr<Policy> make_scan_policy(Perception& perception, PolicyOptions options) {
  return std::make_unique<ScanPolicy>(perception, options);
}

}  // namespace laxray
