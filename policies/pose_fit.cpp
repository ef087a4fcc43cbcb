#include "policies/pose_fit.hpp"

#include <algorithm>
#include <cmath>

namespace laxray {

std::vector<int> pose_violations(const Observation& obs, const SilhouetteCache& cache,
                                 const OccupancyOptions& options) {
  const int W = obs.width();
  const float tol = static_cast<float>(options.depth_tolerance);
  int seen = 0;
  for (uint8_t m : obs.target_mask) seen += m != 0;
  const int n = cache.grid().size();
  std::vector<int> bad(static_cast<size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    const auto& ps = cache.pose(i);
    const SilhouetteCache::Span* spans = cache.spans(i);
    const float* dt = cache.depths(i);
    int covered = 0, violations = 0;
    for (int v = ps.rect.v0; v < ps.rect.v1; ++v) {
      const SilhouetteCache::Span s = spans[v - ps.rect.v0];
      const size_t row = static_cast<size_t>(v) * W;
      for (int u = s.u0; u < s.u1; ++u, ++dt) {
        const float d = obs.depth[row + u];
        if (obs.target_mask[row + u]) {
          ++covered;
          violations += d > 0 && std::abs(*dt - d) > tol;
        } else {
          violations += d > 0 && d > *dt + tol;
        }
      }
    }
    bad[static_cast<size_t>(i)] = violations + (seen - covered);
  }
  return bad;
}

std::vector<uint8_t> best_explaining_poses(const Observation& obs, const SilhouetteCache& cache,
                                           const OccupancyOptions& options) {
  const std::vector<int> bad = pose_violations(obs, cache, options);
  const int best = bad.empty() ? 0 : *std::min_element(bad.begin(), bad.end());
  std::vector<uint8_t> out(bad.size(), 0);
  for (size_t i = 0; i < bad.size(); ++i) out[i] = bad[i] == best;
  return out;
}

}  // namespace laxray
