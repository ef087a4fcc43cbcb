#include "policies/occupancy.hpp"

#include <cmath>

#include "engine/error.hpp"
#include "policies/distribution.hpp"

namespace laxray {

namespace {

std::vector<Vec2> target_footprint(const TargetShape& t) {
  return {{-t.width / 2, -t.depth / 2}, {t.width / 2, -t.depth / 2}, {t.width / 2, t.depth / 2},
          {-t.width / 2, t.depth / 2}};
}

double lerp_grid(double lo, double hi, int i, int n) {
  return n <= 1 ? 0.5 * (lo + hi) : lo + (hi - lo) * i / (n - 1);
}

}  // namespace

TargetPose grid_pose(const PoseGrid& g, const Shelf& s, const TargetShape& t, int index) {
  const int ix = index % g.nx, iz = (index / g.nx) % g.nz, k = index / (g.nx * g.nz);
  const double r = 0.5 * std::sqrt(t.width * t.width + t.depth * t.depth);
  return {lerp_grid(-s.width / 2 + r, s.width / 2 - r, ix, g.nx),
          lerp_grid(r, s.depth - r, iz, g.nz), k * M_PI / g.nrot};
}

SilhouetteCache::SilhouetteCache(const Camera& camera, const Shelf& shelf,
                                 const TargetShape& target, const PoseGrid& grid)
    : camera_(camera), shelf_(shelf), target_(target), grid_(grid) {
  if (grid.nx < 1 || grid.nz < 1 || grid.nrot < 1 || grid.size() > 1000000)
    throw Error("pose grid: nx, nz, nrot must be >= 1 (and at most 10^6 poses in all)");
  if (!(target.width > 0 && target.depth > 0 && target.height > 0))
    throw Error("target shape must have positive width, depth and height");
  const double r = 0.5 * std::sqrt(target.width * target.width + target.depth * target.depth);
  if (2 * r > shelf.width || 2 * r > shelf.depth)
    throw Error("the target does not fit inside the shelf at every rotation");
  const PinholeCamera cam(camera);
  const std::vector<Vec2> local = target_footprint(target);
  std::vector<float> rect_depth;
  poses_.resize(static_cast<size_t>(grid.size()));
  for (int i = 0; i < grid.size(); ++i) {
    // render the target alone at this pose inside its screen rectangle
    const TargetPose p = grid_pose(grid, shelf, target, i);
    const std::vector<Vec2> fp = place_footprint({local.data(), local.size()}, p.x, p.z, p.yaw);
    const PolygonView view{fp.data(), fp.size()};
    const PixelRect rect = prism_screen_rect(cam, view, target.height);
    render_prism_depth(cam, make_prism(view, target.height), rect, rect_depth);
    PoseSilhouette& ps = poses_[static_cast<size_t>(i)];
    ps.rect = rect;
    ps.span_offset = static_cast<uint32_t>(spans_.size());
    ps.depth_offset = static_cast<uint32_t>(depths_.size());
    ps.zmin = INFINITY;
    const int w = rect.u1 - rect.u0;
    // one span per row: first to last covered pixel (contiguous for a convex silhouette)
    for (int v = rect.v0; v < rect.v1; ++v) {
      const float* row = rect_depth.data() + static_cast<size_t>(v - rect.v0) * w;
      int a = 0, b = w;
      while (a < w && row[a] == 0) ++a;
      while (b > a && row[b - 1] == 0) --b;
      spans_.push_back({static_cast<int16_t>(rect.u0 + a), static_cast<int16_t>(rect.u0 + b)});
      for (int u = a; u < b; ++u) {
        // a pixel inside a convex silhouette's row span is always covered; keep the hit depth
        depths_.push_back(row[u]);
        ps.zmin = std::min(ps.zmin, row[u]);
      }
    }
    ps.pixel_count = static_cast<uint32_t>(depths_.size() - ps.depth_offset);
  }
}

bool SilhouetteCache::matches(const Observation& obs) const {
  const Camera& a = camera_;
  const Camera& b = obs.camera;
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.position == b.position && a.yaw_deg == b.yaw_deg &&
         a.pitch_deg == b.pitch_deg && shelf_.width == obs.shelf.width &&
         shelf_.depth == obs.shelf.depth && shelf_.height == obs.shelf.height &&
         target_.width == obs.target.width && target_.depth == obs.target.depth &&
         target_.height == obs.target.height;
}

std::vector<uint8_t> consistent_poses(const Observation& obs, const SilhouetteCache& cache,
                                      const OccupancyOptions& options) {
  const int W = obs.width();
  const float tol = static_cast<float>(options.depth_tolerance);
  const float* D = obs.depth.data();
  const uint8_t* M = obs.target_mask.data();

  // bounding box and count of the seen target pixels
  int mu0 = W, mv0 = obs.height(), mu1 = 0, mv1 = 0, seen = 0;
  for (int v = 0; v < obs.height(); ++v)
    for (int u = 0; u < W; ++u)
      if (M[static_cast<size_t>(v) * W + u]) {
        ++seen;
        mu0 = std::min(mu0, u);
        mu1 = std::max(mu1, u + 1);
        mv0 = std::min(mv0, v);
        mv1 = std::max(mv1, v + 1);
      }

  const int n = cache.grid().size();
  std::vector<uint8_t> ok(static_cast<size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    const SilhouetteCache::PoseSilhouette& ps = cache.pose(i);
    // a silhouette must contain every seen target pixel: its rectangle must hold their box
    if (seen > 0 && (ps.rect.u0 > mu0 || ps.rect.u1 < mu1 || ps.rect.v0 > mv0 || ps.rect.v1 < mv1))
      continue;
    if (seen > 0 && ps.pixel_count < static_cast<uint32_t>(seen)) continue;
    const SilhouetteCache::Span* spans = cache.spans(i);
    const float* dt = cache.depths(i);
    // pixels whose observed depth is at most the silhouette's nearest depth (+tol) hide it
    // whatever the exact target depth there; only the others need the per-pixel depth
    const float hide_all = ps.zmin + tol;
    bool consistent = true;
    int covered = 0;
    for (int v = ps.rect.v0; v < ps.rect.v1 && consistent; ++v) {
      const SilhouetteCache::Span s = spans[v - ps.rect.v0];
      const size_t row = static_cast<size_t>(v) * W;
      for (int u = s.u0; u < s.u1; ++u, ++dt) {
        const float d = D[row + u];
        if (M[row + u]) {
          ++covered;
          if (d > 0 && std::abs(*dt - d) > tol) {
            consistent = false;
            break;
          }
        } else if (d > hide_all && d > *dt + tol) {
          consistent = false;  // the target would be seen here
          break;
        }
      }
    }
    ok[static_cast<size_t>(i)] = consistent && covered == seen;
  }
  return ok;
}

Occupancy occupancy_from_poses(const SilhouetteCache& cache, std::vector<uint8_t> consistent) {
  Occupancy occ;
  occ.width = cache.camera().width;
  occ.height = cache.camera().height;
  occ.total_poses = cache.grid().size();
  occ.consistent_poses = 0;
  for (uint8_t c : consistent) occ.consistent_poses += c;
  const bool fallback = occ.consistent_poses == 0;
  // sum of silhouettes via per-row difference arrays: +1 at a span's start, -1 at its end
  const int W = occ.width, H = occ.height;
  std::vector<int32_t> diff(static_cast<size_t>(W + 1) * H, 0);
  for (int i = 0; i < occ.total_poses; ++i) {
    if (!fallback && !consistent[static_cast<size_t>(i)]) continue;
    const auto& ps = cache.pose(i);
    const SilhouetteCache::Span* spans = cache.spans(i);
    for (int v = ps.rect.v0; v < ps.rect.v1; ++v) {
      const SilhouetteCache::Span s = spans[v - ps.rect.v0];
      if (s.u0 >= s.u1) continue;
      diff[static_cast<size_t>(v) * (W + 1) + s.u0] += 1;
      diff[static_cast<size_t>(v) * (W + 1) + s.u1] -= 1;
    }
  }
  occ.p2d.assign(static_cast<size_t>(W) * H, 0.0);
  double total = 0;
  for (int v = 0; v < H; ++v) {
    int32_t run = 0;
    for (int u = 0; u < W; ++u) {
      run += diff[static_cast<size_t>(v) * (W + 1) + u];
      occ.p2d[static_cast<size_t>(v) * W + u] = run;
      total += run;
    }
  }
  if (total > 0)
    for (double& p : occ.p2d) p /= total;
  occ.p1d = collapse_columns(occ.p2d, W, H);
  occ.entropy = entropy(occ.p1d);
  occ.consistent = std::move(consistent);
  return occ;
}

Occupancy compute_occupancy(const Observation& obs, const SilhouetteCache& cache,
                            const OccupancyOptions& options) {
  validate_observation(obs);
  if (!cache.matches(obs))
    throw Error("occupancy: the silhouette cache was built for another camera, shelf or target");
  return occupancy_from_poses(cache, consistent_poses(obs, cache, options));
}

}  // namespace laxray
