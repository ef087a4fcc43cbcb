#include "laxray/policies/occupancy.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "laxray/base/error.hpp"
#include "laxray/policies/distribution.hpp"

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

namespace {

// per-thread scratch, reused between observations (no allocation per call)
struct Scratch {
  std::vector<float> table;  // range-maximum levels over the band
  struct SeenPixel {
    int u, v;
    float d;
  };
  std::vector<SeenPixel> seen;
};

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

inline int floor_log2(unsigned x) {
  return 31 - __builtin_clz(x);
}

// does any of n pixels have e[u] > z[u] + tol (float arithmetic)?
inline bool row_fails(const float* e, const float* z, int n, float tol) {
  int u = 0;
#if defined(__SSE2__)
  const __m128 t = _mm_set1_ps(tol);
  __m128 any = _mm_setzero_ps();
  for (; u + 4 <= n; u += 4)
    any = _mm_or_ps(any, _mm_cmpgt_ps(_mm_loadu_ps(e + u), _mm_add_ps(_mm_loadu_ps(z + u), t)));
  if (_mm_movemask_ps(any)) return true;
#endif
  bool fail = false;
  for (; u < n; ++u) fail |= e[u] > z[u] + tol;
  return fail;
}

// max over u in [0, n) (n >= 1) of max(a[u], b[u])
inline float range_max2(const float* a, const float* b, int n) {
#if defined(__SSE2__)
  if (n >= 4) {
    __m128 acc = _mm_max_ps(_mm_loadu_ps(a), _mm_loadu_ps(b));
    int u = 4;
    for (; u + 4 <= n; u += 4)
      acc = _mm_max_ps(acc, _mm_max_ps(_mm_loadu_ps(a + u), _mm_loadu_ps(b + u)));
    // the last (overlapping) four: a maximum does not mind seeing a pixel twice
    acc = _mm_max_ps(acc, _mm_max_ps(_mm_loadu_ps(a + n - 4), _mm_loadu_ps(b + n - 4)));
    acc = _mm_max_ps(acc, _mm_shuffle_ps(acc, acc, _MM_SHUFFLE(1, 0, 3, 2)));
    acc = _mm_max_ps(acc, _mm_shuffle_ps(acc, acc, _MM_SHUFFLE(2, 3, 0, 1)));
    return _mm_cvtss_f32(acc);
  }
#endif
  float m = -INFINITY;
  for (int u = 0; u < n; ++u) m = std::max(m, std::max(a[u], b[u]));
  return m;
}

// validate_observation's checks, the per-pixel depth scan branch-free; on any problem
// validate_observation itself runs, to throw its message
void validate_quickly(const Observation& obs) {
  const Camera& c = obs.camera;
  const TargetShape& t = obs.target;
  bool ok = c.width >= 1 && c.height >= 1 && c.width <= 8192 && c.height <= 8192;
  const size_t n = ok ? obs.pixels() : 0;
  ok = ok && obs.depth.size() == n && obs.labels.size() == n && obs.target_mask.size() == n;
  ok = ok && t.width > 0 && t.depth > 0 && t.height > 0 && std::isfinite(t.width) &&
       std::isfinite(t.depth) && std::isfinite(t.height);
  if (ok) {
    // a depth must be finite and not negative (-0 is fine, as for validate_observation)
    const float* d = obs.depth.data();
    size_t i = 0;
    bool bad = false;
#if defined(__SSE2__)
    const __m128 zero = _mm_setzero_ps(), big = _mm_set1_ps(FLT_MAX);
    __m128 any = _mm_setzero_ps();
    for (; i + 4 <= n; i += 4) {
      const __m128 x = _mm_loadu_ps(d + i);
      any = _mm_or_ps(any, _mm_or_ps(_mm_cmpnge_ps(x, zero), _mm_cmpgt_ps(x, big)));
    }
    bad = _mm_movemask_ps(any) != 0;
#endif
    for (; i < n; ++i) bad |= !(d[i] >= 0.0f) || d[i] > FLT_MAX;
    ok = !bad;
  }
  if (!ok) {
    validate_observation(obs);
    throw Error("observation: invalid images or target shape");  // not reached
  }
}

}  // namespace

namespace {

void check_sizes(const Observation& obs, const SilhouetteCache& cache) {
  const size_t n_pixels = obs.pixels();
  if (obs.depth.size() != n_pixels || obs.target_mask.size() != n_pixels)
    throw Error("occupancy: depth and target mask must be " + std::to_string(obs.camera.width) +
                "x" + std::to_string(obs.camera.height) + " (the camera's image size)");
  if (!cache.matches(obs))
    throw Error("occupancy: the silhouette cache was built for another camera, shelf or target");
}

// The exact test of the poses `subset` (all poses when null) into `ok` (one flag per grid pose;
// flags of other poses are left as they are). `band` must hold every tested pose's rectangle:
// the range-maximum tables are built over it only.
void test_poses(const Observation& obs, const SilhouetteCache& cache,
                const OccupancyOptions& options, const PixelRect band,
                const std::vector<int>* subset, std::vector<uint8_t>& ok) {
  const int W = obs.width(), H = obs.height();
  const float tol = static_cast<float>(options.depth_tolerance);
  const float* D = obs.depth.data();
  const uint8_t* M = obs.target_mask.data();
  const int n = subset ? static_cast<int>(subset->size()) : cache.grid().size();
  for (int j = 0; j < n; ++j) ok[static_cast<size_t>(subset ? (*subset)[j] : j)] = 0;
  Scratch& sc = scratch();

  // the seen target pixels, with their bounding box; the four that define the box first (they
  // rule out most poses)
  auto& seen = sc.seen;
  seen.clear();
  for (int v = 0; v < H; ++v) {
    const uint8_t* m = M + static_cast<size_t>(v) * W;
    int count = 0;
    for (int u = 0; u < W; ++u) count += m[u] != 0;
    if (count == 0) continue;
    for (int u = 0; u < W; ++u)
      if (m[u]) seen.push_back({u, v, D[static_cast<size_t>(v) * W + u]});
  }
  int mu0 = W, mv0 = H, mu1 = 0, mv1 = 0;
  if (!seen.empty()) {
    size_t extreme[4] = {0, 0, 0, 0};  // min u, max u, min v, max v
    for (size_t k = 0; k < seen.size(); ++k) {
      const auto& s = seen[k];
      if (s.u < seen[extreme[0]].u) extreme[0] = k;
      if (s.u > seen[extreme[1]].u) extreme[1] = k;
      if (s.v < seen[extreme[2]].v) extreme[2] = k;
      if (s.v > seen[extreme[3]].v) extreme[3] = k;
    }
    mu0 = seen[extreme[0]].u;
    mu1 = seen[extreme[1]].u + 1;
    mv0 = seen[extreme[2]].v;
    mv1 = seen[extreme[3]].v + 1;
    // move them to the front: ascending distinct indices, so no swap disturbs a later one
    std::sort(extreme, extreme + 4);
    const size_t n_extreme = static_cast<size_t>(std::unique(extreme, extreme + 4) - extreme);
    for (size_t j = 0; j < n_extreme; ++j) std::swap(seen[j], seen[extreme[j]]);
    // a seen pixel outside every silhouette: no pose can be consistent
    if (mu0 < band.u0 || mu1 > band.u1 || mv0 < band.v0 || mv1 > band.v1) return;
  }
  const uint32_t n_seen = static_cast<uint32_t>(seen.size());
  if (band.empty()) {
    // no pose covers a pixel: each is consistent exactly when nothing is seen
    if (n_seen == 0)
      for (int j = 0; j < n; ++j) ok[static_cast<size_t>(subset ? (*subset)[j] : j)] = 1;
    return;
  }

  // E = the depth that a hidden silhouette pixel must not exceed (beyond tolerance): the
  // observed depth where the target is not seen, 0 where it is (those pixels have their own
  // rule) or depth is missing. Level k of the table holds the maximum of E over [u, u + 2^k)
  // of each band row.
  const int BW = band.u1 - band.u0, BH = band.v1 - band.v0;
  const size_t level_size = static_cast<size_t>(BW) * BH;
  const int levels =
      floor_log2(static_cast<unsigned>(std::max(1, std::min(cache.max_span_width(), BW)))) + 1;
  // column levels: level a holds the maximum of E over rows [v, v + 2^a) of each column
  const int col_levels =
      floor_log2(static_cast<unsigned>(std::max(1, std::min(cache.max_rect_height(), BH)))) + 1;
  auto& table = sc.table;
  if (table.size() < level_size * (levels + col_levels))
    table.resize(level_size * (levels + col_levels));
  float* E = table.data();
  for (int v = 0; v < BH; ++v) {
    const size_t src = static_cast<size_t>(v + band.v0) * W + band.u0;
    const float* d = D + src;
    const uint8_t* m = M + src;
    float* e = E + static_cast<size_t>(v) * BW;
    // (a NaN, which compute_occupancy rejects, counts as missing: the maxima below must not
    // meet one)
    for (int u = 0; u < BW; ++u) e[u] = m[u] == 0 && d[u] == d[u] ? d[u] : 0.0f;
  }
  for (int k = 1; k < levels; ++k) {
    const int half = 1 << (k - 1), valid = BW - (1 << k) + 1;
    const float* prev = E + (k - 1) * level_size;
    float* cur = E + k * level_size;
    for (int v = 0; v < BH; ++v) {
      const float* a = prev + static_cast<size_t>(v) * BW;
      float* c = cur + static_cast<size_t>(v) * BW;
      for (int u = 0; u < valid; ++u) c[u] = std::max(a[u], a[u + half]);
    }
  }
  auto column_level = [&](int a) { return a == 0 ? E : E + (levels + a - 1) * level_size; };
  for (int a = 1; a < col_levels; ++a) {
    const int half = 1 << (a - 1), valid = BH - (1 << a) + 1;
    const float* prev = column_level(a - 1);
    float* cur = column_level(a);
    for (int v = 0; v < valid; ++v) {
      const float* p0 = prev + static_cast<size_t>(v) * BW;
      const float* p1 = prev + static_cast<size_t>(v + half) * BW;
      float* c = cur + static_cast<size_t>(v) * BW;
      for (int u = 0; u < BW; ++u) c[u] = std::max(p0[u], p1[u]);
    }
  }

  for (int j = 0; j < n; ++j) {
    const int i = subset ? (*subset)[j] : j;
    const SilhouetteCache::PoseSilhouette& ps = cache.pose(i);
    const SilhouetteCache::Span* spans = cache.spans(i);
    const float* dt = cache.depths(i);
    const uint32_t* row_index = cache.row_depth_index(i);
    if (n_seen > 0) {
      // a silhouette must contain every seen target pixel: its rectangle must hold their box
      if (ps.rect.u0 > mu0 || ps.rect.u1 < mu1 || ps.rect.v0 > mv0 || ps.rect.v1 < mv1) continue;
      if (ps.pixel_count < n_seen) continue;
      bool covered = true;
      for (const auto& s : seen) {
        const int r = s.v - ps.rect.v0;
        const SilhouetteCache::Span sp = spans[r];
        if (s.u < sp.u0 || s.u >= sp.u1) {
          covered = false;
          break;
        }
        const float z = dt[row_index[r] + (s.u - sp.u0)];
        if (s.d > 0 && std::abs(z - s.d) > tol) {
          covered = false;
          break;
        }
      }
      if (!covered) continue;
    }
    // hidden pixels: fail where E > target depth + tolerance. First the whole rectangle: its
    // maximum of E at most the nearest target depth + tolerance accepts the pose
    if (ps.rect.empty()) {  // off the image: nothing can show it
      ok[static_cast<size_t>(i)] = 1;
      continue;
    }
    {
      const int h = ps.rect.v1 - ps.rect.v0, a = floor_log2(static_cast<unsigned>(h));
      const float* c = column_level(a) + (ps.rect.u0 - band.u0);
      const float* r0 = c + static_cast<size_t>(ps.rect.v0 - band.v0) * BW;
      const float* r1 = c + static_cast<size_t>(ps.rect.v1 - (1 << a) - band.v0) * BW;
      if (range_max2(r0, r1, ps.rect.u1 - ps.rect.u0) <= ps.zmin + tol) {
        ok[static_cast<size_t>(i)] = 1;
        continue;
      }
    }
    const float* row_lo = cache.row_zmin(i);
    const float* row_hi = cache.row_zmax(i);
    bool consistent = true;
    for (int r = 0, rows = ps.rect.v1 - ps.rect.v0; r < rows; ++r) {
      const SilhouetteCache::Span sp = spans[r];
      const int w = sp.u1 - sp.u0;
      if (w <= 0) continue;
      const int k = floor_log2(static_cast<unsigned>(w));
      const float* lv = E + k * level_size + static_cast<size_t>(ps.rect.v0 + r - band.v0) * BW;
      const int a = sp.u0 - band.u0;
      const float emax = std::max(lv[a], lv[a + w - (1 << k)]);
      if (emax <= row_lo[r] + tol) continue;  // every pixel of the row hides the target
      if (emax > row_hi[r] + tol) {           // one pixel would see it
        consistent = false;
        break;
      }
      const float* e = E + static_cast<size_t>(ps.rect.v0 + r - band.v0) * BW + a;
      const float* z = dt + row_index[r];
      if (row_fails(e, z, w, tol)) {
        consistent = false;
        break;
      }
    }
    ok[static_cast<size_t>(i)] = consistent;
  }
}

}  // namespace

std::vector<uint8_t> consistent_poses(const Observation& obs, const SilhouetteCache& cache,
                                      const OccupancyOptions& options) {
  check_sizes(obs, cache);
  std::vector<uint8_t> ok(static_cast<size_t>(cache.grid().size()), 0);
  test_poses(obs, cache, options, cache.band(), nullptr, ok);
  return ok;
}

ChangedPoses poses_meeting_change(const Observation& obs, const Observation& parent,
                                  const SilhouetteCache& cache, const PixelRect& changed) {
  const int W = obs.width();
  const PixelRect c{std::max(0, changed.u0), std::max(0, changed.v0), std::min(W, changed.u1),
                    std::min(obs.height(), changed.v1)};
  ChangedPoses out;
  if (c.empty()) return out;
  // which pixels of the rectangle really differ (a push leaves most of its bounding box as it
  // was), as a summed-area table: sat[(v + 1) * (cw + 1) + u + 1] = changed pixels in [0, v] x
  // [0, u] of the rectangle
  const int cw = c.u1 - c.u0, ch = c.v1 - c.v0;
  std::vector<int32_t> sat(static_cast<size_t>(cw + 1) * (ch + 1), 0);
  for (int v = 0; v < ch; ++v) {
    int32_t row = 0;
    for (int u = 0; u < cw; ++u) {
      const size_t p = static_cast<size_t>(v + c.v0) * W + (u + c.u0);
      const bool seen_differs = (obs.target_mask[p] != 0) != (parent.target_mask[p] != 0);
      out.target_changed |= seen_differs;
      row += seen_differs || obs.labels[p] != parent.labels[p] ||
             std::memcmp(&obs.depth[p], &parent.depth[p], sizeof(float)) != 0;
      sat[static_cast<size_t>(v + 1) * (cw + 1) + u + 1] =
          sat[static_cast<size_t>(v) * (cw + 1) + u + 1] + row;
    }
  }
  auto changed_in = [&](int u0, int v0, int u1, int v1) {  // rectangle coordinates
    const size_t s = static_cast<size_t>(cw + 1);
    return sat[v1 * s + u1] - sat[v0 * s + u1] - sat[v1 * s + u0] + sat[v0 * s + u0];
  };
  // the poses whose rectangle holds a changed pixel (no other pose's silhouette sees one)
  PixelRect band{W, obs.height(), 0, 0};
  for (int i = 0; i < cache.grid().size(); ++i) {
    const PixelRect& r = cache.pose(i).rect;
    const int u0 = std::max(r.u0, c.u0) - c.u0, u1 = std::min(r.u1, c.u1) - c.u0;
    const int v0 = std::max(r.v0, c.v0) - c.v0, v1 = std::min(r.v1, c.v1) - c.v0;
    if (r.empty() || u0 >= u1 || v0 >= v1 || changed_in(u0, v0, u1, v1) == 0) continue;
    out.poses.push_back(i);
    band = {std::min(band.u0, r.u0), std::min(band.v0, r.v0), std::max(band.u1, r.u1),
            std::max(band.v1, r.v1)};
  }
  if (!out.poses.empty()) out.band = band;
  return out;
}

std::vector<uint8_t> consistent_poses_update(const Observation& obs, const SilhouetteCache& cache,
                                             const OccupancyOptions& options,
                                             const Observation& parent,
                                             const std::vector<uint8_t>& parent_flags,
                                             const PixelRect& changed) {
  check_sizes(obs, cache);
  check_sizes(parent, cache);
  if (parent_flags.size() != static_cast<size_t>(cache.grid().size()))
    throw Error("occupancy: the parent's pose flags do not match the grid");
  const ChangedPoses affected = poses_meeting_change(obs, parent, cache, changed);
  if (affected.target_changed) return consistent_poses(obs, cache, options);
  // only the poses whose rectangle meets the change can decide differently
  std::vector<uint8_t> ok = parent_flags;
  if (!affected.poses.empty()) test_poses(obs, cache, options, affected.band, &affected.poses, ok);
  return ok;
}

namespace {

// a distribution's size fields and its pose count, with the flags made 0 / 1 (checked against
// the grid)
Occupancy counted_poses(const SilhouetteCache& cache, std::vector<uint8_t>& consistent) {
  if (consistent.size() != static_cast<size_t>(cache.grid().size()))
    throw Error("occupancy: " + std::to_string(consistent.size()) + " pose flags for a grid of " +
                std::to_string(cache.grid().size()) + " poses");
  Occupancy occ;
  occ.width = cache.camera().width;
  occ.height = cache.camera().height;
  occ.total_poses = cache.grid().size();
  for (uint8_t& c : consistent) {
    c = c != 0;
    occ.consistent_poses += c;
  }
  return occ;
}

}  // namespace

Occupancy occupancy_from_poses(const SilhouetteCache& cache, std::vector<uint8_t> consistent) {
  Occupancy occ = counted_poses(cache, consistent);
  const bool fallback = occ.consistent_poses == 0;
  // sum of silhouettes via per-row difference arrays over the band (no silhouette reaches
  // outside it): +1 at a span's start, -1 at its end
  const int W = occ.width, H = occ.height;
  const PixelRect band = cache.band();
  const int BW = std::max(0, band.u1 - band.u0), BH = std::max(0, band.v1 - band.v0);
  const ptrdiff_t stride = BW + 1;
  std::vector<int32_t> diff(static_cast<size_t>(stride) * BH, 0);
  int32_t* const d0 = diff.data();
  uint64_t total = 0;
  for (int i = 0; i < occ.total_poses; ++i) {
    if (!fallback && !consistent[static_cast<size_t>(i)]) continue;
    const SilhouetteCache::PoseSilhouette& ps = cache.pose(i);
    const SilhouetteCache::Span* spans = cache.spans(i);
    const PixelRect r = ps.rect;
    total += ps.pixel_count;
    // an empty row's span has u0 == u1: its +1 and -1 cancel
    ptrdiff_t base = (r.v0 - band.v0) * stride - band.u0;
    for (int k = 0, rows = r.v1 - r.v0; k < rows; ++k, base += stride) {
      const SilhouetteCache::Span sp = spans[k];
      d0[base + sp.u0] += 1;
      d0[base + sp.u1] -= 1;
    }
  }
  occ.p2d.resize(static_cast<size_t>(W) * H);
  occ.p1d.assign(static_cast<size_t>(W), 0.0);
  // normalised by the total coverage (the sum of the silhouettes' pixel counts); P(x) sums the
  // rows in order, as collapse_columns does
  const double norm = static_cast<double>(total);
  std::vector<int32_t> run(static_cast<size_t>(BW));
  for (int v = 0; v < BH; ++v) {
    const int32_t* d = diff.data() + static_cast<size_t>(v) * (BW + 1);
    int32_t acc = 0;
    for (int u = 0; u < BW; ++u) run[u] = acc += d[u];
    if (total == 0) continue;
    double* p = occ.p2d.data() + static_cast<size_t>(v + band.v0) * W + band.u0;
    double* col = occ.p1d.data() + band.u0;
    for (int u = 0; u < BW; ++u) {
      p[u] = run[u] / norm;
      col[u] += p[u];
    }
  }
  occ.entropy = entropy(occ.p1d);
  occ.consistent = std::move(consistent);
  return occ;
}

Occupancy occupancy_columns_from_poses(const SilhouetteCache& cache,
                                       std::vector<uint8_t> consistent,
                                       const ColumnCoverage& coverage) {
  Occupancy occ = counted_poses(cache, consistent);
  occ.p1d.assign(static_cast<size_t>(occ.width), 0.0);
  for (int u = 0; u < occ.width && coverage.total > 0; ++u)
    occ.p1d[static_cast<size_t>(u)] = static_cast<double>(coverage.count[static_cast<size_t>(u)]) /
                                      static_cast<double>(coverage.total);
  occ.entropy = entropy(occ.p1d);
  occ.consistent = std::move(consistent);
  return occ;
}

std::vector<uint8_t> validated_consistent_poses(const Observation& obs,
                                                const SilhouetteCache& cache,
                                                const OccupancyOptions& options) {
  validate_quickly(obs);
  if (!(options.depth_tolerance >= 0) || !std::isfinite(options.depth_tolerance))
    throw Error("occupancy: the depth tolerance must be a non-negative number");
  if (!cache.matches(obs))
    throw Error("occupancy: the silhouette cache was built for another camera, shelf or target");
  return consistent_poses(obs, cache, options);
}

Occupancy compute_occupancy(const Observation& obs, const SilhouetteCache& cache,
                            const OccupancyOptions& options) {
  return occupancy_from_poses(cache, validated_consistent_poses(obs, cache, options));
}

}  // namespace laxray
