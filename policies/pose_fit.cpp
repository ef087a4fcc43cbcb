#include "policies/pose_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace laxray {

std::vector<int> pose_violations(const Observation& obs, const SilhouetteCache& cache,
                                 const OccupancyOptions& options) {
  return pose_violations_capped(obs, cache, options, std::numeric_limits<int>::max() - 1);
}

std::vector<int> pose_violations_capped(const Observation& obs, const SilhouetteCache& cache,
                                        const OccupancyOptions& options, int cap) {
  const int W = obs.width(), H = obs.height();
  const float tol = static_cast<float>(options.depth_tolerance);
  // the seen target pixels: a pose that leaves more than `cap` of them uncovered is decided
  // without looking at its silhouette's other pixels
  struct Seen {
    int u, v;
  };
  std::vector<Seen> seen;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (obs.target_mask[static_cast<size_t>(v) * W + u]) seen.push_back({u, v});
  const int n = cache.grid().size();
  std::vector<int> bad(static_cast<size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    const auto& ps = cache.pose(i);
    const SilhouetteCache::Span* spans = cache.spans(i);
    int uncovered = 0;
    for (size_t k = 0; k < seen.size() && uncovered <= cap; ++k) {
      const Seen& s = seen[k];
      const bool inside = s.v >= ps.rect.v0 && s.v < ps.rect.v1 &&
                          s.u >= spans[s.v - ps.rect.v0].u0 && s.u < spans[s.v - ps.rect.v0].u1;
      uncovered += !inside;
    }
    // then every silhouette pixel, row by row, until the count passes the cap
    const float* dt = cache.depths(i);
    int violations = uncovered;
    for (int v = ps.rect.v0; v < ps.rect.v1 && violations <= cap; ++v) {
      const SilhouetteCache::Span s = spans[v - ps.rect.v0];
      const size_t row = static_cast<size_t>(v) * W;
      for (int u = s.u0; u < s.u1; ++u, ++dt) {
        const float d = obs.depth[row + u];
        if (obs.target_mask[row + u])
          violations += d > 0 && std::abs(*dt - d) > tol;
        else
          violations += d > 0 && d > *dt + tol;
      }
    }
    bad[static_cast<size_t>(i)] = std::min(cap + 1, violations);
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
