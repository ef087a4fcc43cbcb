#include "laxray/perception/pose_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "laxray/perception/consistency_update.hpp"

namespace laxray {

std::vector<int> pose_violations(const Observation& obs, const SilhouetteCache& cache,
                                 const OccupancyOptions& options) {
  return pose_violations_capped(obs, cache, options, std::numeric_limits<int>::max() - 1);
}

namespace {

struct SeenPixel {
  int u, v;
};

// the seen target pixels, in image order
std::vector<SeenPixel> seen_pixels(const Observation& obs) {
  std::vector<SeenPixel> seen;
  const int W = obs.width();
  for (int v = 0; v < obs.height(); ++v) {
    const uint8_t* row = obs.target_mask.data() + static_cast<size_t>(v) * W;
    if (std::find_if(row, row + W, [](uint8_t m) { return m != 0; }) == row + W) continue;
    for (int u = 0; u < W; ++u)
      if (row[u]) seen.push_back({u, v});
  }
  return seen;
}

// one pose's violating pixels, or cap + 1 once they pass the cap
int capped_count(const Observation& obs, const SilhouetteCache& cache, float tol, int cap,
                 const std::vector<SeenPixel>& seen, int i) {
  const int W = obs.width();
  const auto& ps = cache.pose(i);
  const SilhouetteCache::Span* spans = cache.spans(i);
  // seen target pixels it leaves uncovered: a pose that leaves more than `cap` of them is
  // decided without looking at its silhouette's other pixels
  int uncovered = 0;
  for (size_t k = 0; k < seen.size() && uncovered <= cap; ++k) {
    const SeenPixel& s = seen[k];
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
  return std::min(cap + 1, violations);
}

}  // namespace

std::vector<int> pose_violations_capped(const Observation& obs, const SilhouetteCache& cache,
                                        const OccupancyOptions& options, int cap) {
  const float tol = static_cast<float>(options.depth_tolerance);
  const std::vector<SeenPixel> seen = seen_pixels(obs);
  const int n = cache.grid().size();
  std::vector<int> bad(static_cast<size_t>(n), 0);
  for (int i = 0; i < n; ++i)
    bad[static_cast<size_t>(i)] = capped_count(obs, cache, tol, cap, seen, i);
  return bad;
}

std::vector<int> pose_violations_to_minimum(const Observation& obs, const SilhouetteCache& cache,
                                            const OccupancyOptions& options) {
  const float tol = static_cast<float>(options.depth_tolerance);
  const std::vector<SeenPixel> seen = seen_pixels(obs);
  const int n = cache.grid().size();
  std::vector<int> bad(static_cast<size_t>(n), 0);
  int fewest = std::numeric_limits<int>::max() - 1;
  for (int i = 0; i < n; ++i) {
    bad[static_cast<size_t>(i)] = capped_count(obs, cache, tol, fewest, seen, i);
    fewest = std::min(fewest, bad[static_cast<size_t>(i)]);
  }
  // a count stopped at an earlier, larger cap is still above the final minimum
  for (int& b : bad) b = std::min(b, fewest + 1);
  return bad;
}

std::vector<int> pose_violations_capped_update(const Observation& obs, const SilhouetteCache& cache,
                                               const OccupancyOptions& options, int cap,
                                               const Observation& parent,
                                               const std::vector<int>& parent_counts,
                                               const PixelRect& changed) {
  const ChangedPoses affected = poses_meeting_change(obs, parent, cache, changed);
  if (affected.target_changed || parent_counts.size() != static_cast<size_t>(cache.grid().size()))
    return pose_violations_capped(obs, cache, options, cap);
  const float tol = static_cast<float>(options.depth_tolerance);
  const std::vector<SeenPixel> seen = seen_pixels(obs);
  std::vector<int> bad = parent_counts;
  for (int i : affected.poses)
    bad[static_cast<size_t>(i)] = capped_count(obs, cache, tol, cap, seen, i);
  return bad;
}

}  // namespace laxray
