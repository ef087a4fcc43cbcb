#include "laxray/perception/pose_grid.hpp"

#include <cmath>

#include "laxray/base/error.hpp"

namespace laxray {

namespace {

std::vector<Vec2> target_footprint(const TargetShape& t) {
  return {{-t.width / 2, -t.depth / 2},
          {t.width / 2, -t.depth / 2},
          {t.width / 2, t.depth / 2},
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
  if (grid.nx < 1 || grid.nz < 1 || grid.nrot < 1 || grid.nx > 1000000 || grid.nz > 1000000 ||
      grid.nrot > 1000000 || static_cast<long long>(grid.nx) * grid.nz * grid.nrot > 1000000)
    throw Error("pose grid: nx, nz, nrot must be >= 1 (and at most 10^6 poses in all)");
  if (!(target.width > 0 && target.depth > 0 && target.height > 0) ||
      !std::isfinite(target.width) || !std::isfinite(target.depth) || !std::isfinite(target.height))
    throw Error("target shape must have positive finite width, depth and height");
  if (camera.width < 1 || camera.height < 1 || camera.width > 8192 || camera.height > 8192)
    throw Error("silhouette cache: camera image size must be in [1, 8192] pixels");
  const double r = 0.5 * std::sqrt(target.width * target.width + target.depth * target.depth);
  if (2 * r > shelf.width || 2 * r > shelf.depth)
    throw Error("the target does not fit inside the shelf at every rotation");
  const PinholeCamera cam(camera);
  const std::vector<Vec2> local = target_footprint(target);
  std::vector<float> rect_depth;
  poses_.resize(static_cast<size_t>(grid.size()));
  band_ = {camera.width, camera.height, 0, 0};
  for (int i = 0; i < grid.size(); ++i) {
    // render the target alone at this pose inside its screen rectangle
    const TargetPose p = grid_pose(grid, shelf, target, i);
    const std::vector<Vec2> fp = place_footprint({local.data(), local.size()}, p.x, p.z, p.yaw);
    const PolygonView view{fp.data(), fp.size()};
    PixelRect rect = prism_screen_rect(cam, view, target.height);
    if (rect.empty()) rect = {0, 0, 0, 0};
    render_prism_depth(cam, make_prism(view, target.height), rect, rect_depth);
    PoseSilhouette& ps = poses_[static_cast<size_t>(i)];
    ps.rect = rect;
    ps.span_offset = static_cast<uint32_t>(spans_.size());
    ps.depth_offset = static_cast<uint32_t>(depths_.size());
    ps.zmin = INFINITY;
    ps.zmax = -INFINITY;
    const int w = rect.u1 - rect.u0;
    // one span per row: first to last covered pixel (contiguous for a convex silhouette)
    for (int v = rect.v0; v < rect.v1; ++v) {
      const float* row = rect_depth.data() + static_cast<size_t>(v - rect.v0) * w;
      int a = 0, b = w;
      while (a < w && row[a] == 0) ++a;
      while (b > a && row[b - 1] == 0) --b;
      spans_.push_back({static_cast<int16_t>(rect.u0 + a), static_cast<int16_t>(rect.u0 + b)});
      row_depth_.push_back(static_cast<uint32_t>(depths_.size() - ps.depth_offset));
      float lo = INFINITY, hi = -INFINITY;
      for (int u = a; u < b; ++u) {
        // a pixel inside a convex silhouette's row span is always covered; keep the hit depth
        depths_.push_back(row[u]);
        lo = std::min(lo, row[u]);
        hi = std::max(hi, row[u]);
      }
      row_zmin_.push_back(lo);
      row_zmax_.push_back(hi);
      ps.zmin = std::min(ps.zmin, lo);
      ps.zmax = std::max(ps.zmax, hi);
      max_span_ = std::max(max_span_, b - a);
    }
    ps.pixel_count = static_cast<uint32_t>(depths_.size() - ps.depth_offset);
    if (!rect.empty()) {
      max_rect_height_ = std::max(max_rect_height_, rect.v1 - rect.v0);
      band_.u0 = std::min(band_.u0, rect.u0);
      band_.v0 = std::min(band_.v0, rect.v0);
      band_.u1 = std::max(band_.u1, rect.u1);
      band_.v1 = std::max(band_.v1, rect.v1);
    }
  }
  if (band_.empty()) band_ = {0, 0, 0, 0};
}

bool SilhouetteCache::matches(const Observation& obs) const {
  // the silhouettes do not depend on the boards' thickness
  return camera_ == obs.camera && shelf_.width == obs.shelf.width &&
         shelf_.depth == obs.shelf.depth && shelf_.height == obs.shelf.height &&
         target_.width == obs.target.width && target_.depth == obs.target.depth &&
         target_.height == obs.target.height;
}

}  // namespace laxray
