// Gupta-2013 (policy_gupta.hpp): its option table, its occupancy under either reading, and the
// policy: DAR's choice (policy_dar.cpp) on that occupancy.
#include "laxray/policies/policy_gupta.hpp"

#include <algorithm>

#include "laxray/base/empty_depth_cache.hpp"
#include "laxray/policies/policy_common.hpp"

namespace laxray {

const OptionTable<GuptaOptions>& gupta_option_table() {
  static const OptionTable<GuptaOptions> table = [] {
    OptionTable<GuptaOptions> t;
    t.choice("occupancy", &GuptaOptions::occupancy, {"pixels", "hidden_depth"},
             "P(x) from the seen occluder pixels per column, or from the depth hidden behind "
             "them (the unexplored floor area, [17]'s volume on a shelf)");
    return t;
  }();
  return table;
}

std::vector<double> gupta_occupancy(const Observation& obs, const GuptaOptions& options,
                                    const std::vector<float>& empty_depth) {
  const size_t W = static_cast<size_t>(obs.width());
  std::vector<double> p(W, 0.0);
  const bool hidden_depth = options.occupancy == "hidden_depth";
  for (size_t i = 0; i < obs.pixels(); ++i) {
    if (obs.labels[i] == kNoObject) continue;
    double& column = p[i % W];
    if (!hidden_depth) {
      column += 1;
    } else if (obs.depth[i] > 0 && empty_depth[i] > 0) {
      // the ray's hidden stretch behind the seen surface, to the back wall or the floor
      column = std::max(column, static_cast<double>(empty_depth[i]) - obs.depth[i]);
    }
  }
  double total = 0;
  for (double v : p) total += v;
  if (total > 0)
    for (double& v : p) v /= total;
  return p;
}

namespace {

// DAR on the seen occluders alone: P(x) from their shapes, no target-shape prior
class GuptaPolicy : public MemoryPolicy {
 public:
  GuptaPolicy(Perception& perception, PolicyOptions options)
      : MemoryPolicy(perception, options), cover_rule_(options_.candidates.baseline_cover_rule) {}
  std::string name() const override { return "gupta"; }

  Decision decide(const Observation& obs) override {
    Decision d;
    static const std::vector<float> kNone;
    d.p1d =
        gupta_occupancy(obs, options_.gupta,
                        options_.gupta.occupancy == "hidden_depth" ? empty_depth_.of(obs) : kNone);
    d.consistent_poses = -1;
    // Gupta-2013's occupancy has no target poses: pose counts do not apply to it, and its
    // minimum stays over its own normalised P(x) (history.values, policies/history.hpp)
    HistoryOptions own = options_.history;
    own.values = HistoryOptions::Values::kDistribution;
    record_history(d, memory_, true, own);
    choose_by_area_reduction(obs, memory_, options_.candidates, cover_rule_, d);
    return d;
  }

 private:
  bool cover_rule_;              // DAR's rule, with candidates.baseline_cover_rule
  EmptyDepthCache empty_depth_;  // the hidden_depth reading's
};

}  // namespace

std::unique_ptr<Policy> make_gupta_policy(Perception& perception, PolicyOptions options) {
  return std::make_unique<GuptaPolicy>(perception, options);
}

}  // namespace laxray
