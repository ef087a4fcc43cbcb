// Gupta-2013's occupancy under either reading (gupta.hpp).
#include "laxray/policies/gupta.hpp"

#include <algorithm>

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

}  // namespace laxray
