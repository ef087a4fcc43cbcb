#include "laxray/privileged/particle_coverage.hpp"

#include <algorithm>

namespace laxray {

namespace {

Vec2 centroid(PolygonView p) {
  Vec2 c{0, 0};
  for (size_t k = 0; k < p.n; ++k) c = c + p.v[k];
  return (1.0 / static_cast<double>(std::max<size_t>(p.n, 1))) * c;
}

}  // namespace

void add_particle_coverage(const BeliefSample& truth, const std::vector<BeliefSample>& samples,
                           double tol, ParticleCoverage& out) {
  // the target's centre
  const Vec2 t = centroid(truth.polygon(static_cast<size_t>(truth.target)));
  Box2 spread{kInf, kInf, -kInf, -kInf};
  for (const BeliefSample& s : samples) {
    const Vec2 c = centroid(s.polygon(static_cast<size_t>(s.target)));
    spread = {std::min(spread.min_x, c.x), std::min(spread.min_z, c.z), std::max(spread.max_x, c.x),
              std::max(spread.max_z, c.z)};
  }
  ++out.target_cases;
  out.target += t.x >= spread.min_x - tol && t.x <= spread.max_x + tol &&
                t.z >= spread.min_z - tol && t.z <= spread.max_z + tol;
  for (size_t i = 0; i < truth.object_count(); ++i) {
    if (static_cast<int>(i) == truth.target) continue;
    if (truth.label[i] != kNoObject) {
      // a seen object's back
      const double back = polygon_bounds(truth.polygon(i)).max_z;
      double lo = kInf, hi = -kInf;
      for (const BeliefSample& s : samples) {
        const int j = s.object_of_label(truth.label[i]);
        if (j < 0) continue;
        const double b = polygon_bounds(s.polygon(static_cast<size_t>(j))).max_z;
        lo = std::min(lo, b);
        hi = std::max(hi, b);
      }
      ++out.back_cases;
      out.backs += back >= lo - tol && back <= hi + tol;
      continue;
    }
    // a wholly unseen object
    bool met = false;
    for (const BeliefSample& s : samples)
      for (size_t j = 0; j < s.object_count() && !met; ++j)
        met = static_cast<int>(j) != s.target && s.label[j] == kNoObject &&
              polygons_overlap(truth.polygon(i), s.polygon(j));
    ++out.hidden_cases;
    out.hidden += met;
  }
}

}  // namespace laxray
