#include "laxray/perception/consistency.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <string>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "laxray/base/error.hpp"
#include "laxray/perception/consistency_detail.hpp"

namespace laxray {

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
  ok = ok && obs.reveal > 0 && obs.reveal <= 1;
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

void check_occupancy_sizes(const Observation& obs, const SilhouetteCache& cache) {
  const size_t n_pixels = obs.pixels();
  if (obs.depth.size() != n_pixels || obs.target_mask.size() != n_pixels)
    throw Error("occupancy: depth and target mask must be " + std::to_string(obs.camera.width) +
                "x" + std::to_string(obs.camera.height) + " (the camera's image size)");
  if (!cache.matches(obs))
    throw Error("occupancy: the silhouette cache was built for another camera, shelf or target");
}

namespace {

// The seen target pixels into `seen`, the four that define their bounding box first (they rule
// out most poses), and that box (empty: u0 = width, v0 = height, u1 = v1 = 0, when none).
PixelRect gather_seen(const Observation& obs, std::vector<Scratch::SeenPixel>& seen) {
  const int W = obs.width(), H = obs.height();
  const float* D = obs.depth.data();
  const uint8_t* M = obs.target_mask.data();
  seen.clear();
  for (int v = 0; v < H; ++v) {
    const uint8_t* m = M + static_cast<size_t>(v) * W;
    int count = 0;
    for (int u = 0; u < W; ++u) count += m[u] != 0;
    if (count == 0) continue;
    for (int u = 0; u < W; ++u)
      if (m[u]) seen.push_back({u, v, D[static_cast<size_t>(v) * W + u]});
  }
  if (seen.empty()) return {W, H, 0, 0};
  size_t extreme[4] = {0, 0, 0, 0};  // min u, max u, min v, max v
  for (size_t k = 0; k < seen.size(); ++k) {
    const auto& s = seen[k];
    if (s.u < seen[extreme[0]].u) extreme[0] = k;
    if (s.u > seen[extreme[1]].u) extreme[1] = k;
    if (s.v < seen[extreme[2]].v) extreme[2] = k;
    if (s.v > seen[extreme[3]].v) extreme[3] = k;
  }
  const PixelRect box{seen[extreme[0]].u, seen[extreme[2]].v, seen[extreme[1]].u + 1,
                      seen[extreme[3]].v + 1};
  // move them to the front: ascending distinct indices, so no swap disturbs a later one
  std::sort(extreme, extreme + 4);
  const size_t n_extreme = static_cast<size_t>(std::unique(extreme, extreme + 4) - extreme);
  for (size_t j = 0; j < n_extreme; ++j) std::swap(seen[j], seen[extreme[j]]);
  return box;
}

// Range maxima of E over the band, E = the depth that a hidden silhouette pixel must not exceed
// (beyond tolerance): the observed depth where the target is not seen, 0 where it is (those
// pixels have their own rule) or depth is missing. Row level k holds the maximum of E over
// [u, u + 2^k) of each band row; column level a the maximum over rows [v, v + 2^a).
struct RangeTables {
  float* E = nullptr;  // (levels + col_levels - 1) x band height x band width
  size_t level_size = 0;
  int levels = 0, bw = 0;
  PixelRect band;
  float* row_level(int k) const { return E + k * level_size; }
  float* column_level(int a) const { return a == 0 ? E : E + (levels + a - 1) * level_size; }
};

RangeTables range_tables(const Observation& obs, const SilhouetteCache& cache,
                         const PixelRect& band, std::vector<float>& table) {
  const int W = obs.width();
  const int BW = band.u1 - band.u0, BH = band.v1 - band.v0;
  RangeTables t;
  t.level_size = static_cast<size_t>(BW) * BH;
  t.levels =
      floor_log2(static_cast<unsigned>(std::max(1, std::min(cache.max_span_width(), BW)))) + 1;
  const int col_levels =
      floor_log2(static_cast<unsigned>(std::max(1, std::min(cache.max_rect_height(), BH)))) + 1;
  if (table.size() < t.level_size * (t.levels + col_levels))
    table.resize(t.level_size * (t.levels + col_levels));
  float* E = table.data();
  t.E = E;
  t.bw = BW;
  t.band = band;
  for (int v = 0; v < BH; ++v) {
    const size_t src = static_cast<size_t>(v + band.v0) * W + band.u0;
    const float* d = obs.depth.data() + src;
    const uint8_t* m = obs.target_mask.data() + src;
    float* e = E + static_cast<size_t>(v) * BW;
    // (a NaN, which compute_occupancy rejects, counts as missing: the maxima below must not
    // meet one)
    for (int u = 0; u < BW; ++u) e[u] = m[u] == 0 && d[u] == d[u] ? d[u] : 0.0f;
  }
  for (int k = 1; k < t.levels; ++k) {
    const int half = 1 << (k - 1), valid = BW - (1 << k) + 1;
    const float* prev = E + (k - 1) * t.level_size;
    float* cur = E + k * t.level_size;
    for (int v = 0; v < BH; ++v) {
      const float* a = prev + static_cast<size_t>(v) * BW;
      float* c = cur + static_cast<size_t>(v) * BW;
      for (int u = 0; u < valid; ++u) c[u] = std::max(a[u], a[u + half]);
    }
  }
  for (int a = 1; a < col_levels; ++a) {
    const int half = 1 << (a - 1), valid = BH - (1 << a) + 1;
    const float* prev = t.column_level(a - 1);
    float* cur = t.column_level(a);
    for (int v = 0; v < valid; ++v) {
      const float* p0 = prev + static_cast<size_t>(v) * BW;
      const float* p1 = prev + static_cast<size_t>(v + half) * BW;
      float* c = cur + static_cast<size_t>(v) * BW;
      for (int u = 0; u < BW; ++u) c[u] = std::max(p0[u], p1[u]);
    }
  }
  return t;
}

// does pose i's silhouette contain every seen target pixel (its rectangle must hold their box
// `box`), at its depth within tolerance where that depth is known?
bool covers_seen(const SilhouetteCache& cache, int i, const std::vector<Scratch::SeenPixel>& seen,
                 const PixelRect& box, float tol) {
  const SilhouetteCache::PoseSilhouette& ps = cache.pose(i);
  if (ps.rect.u0 > box.u0 || ps.rect.u1 < box.u1 || ps.rect.v0 > box.v0 || ps.rect.v1 < box.v1)
    return false;
  if (ps.pixel_count < seen.size()) return false;
  const SilhouetteCache::Span* spans = cache.spans(i);
  const float* dt = cache.depths(i);
  const uint32_t* row_index = cache.row_depth_index(i);
  for (const auto& s : seen) {
    const int r = s.v - ps.rect.v0;
    const SilhouetteCache::Span sp = spans[r];
    if (s.u < sp.u0 || s.u >= sp.u1) return false;
    const float z = dt[row_index[r] + (s.u - sp.u0)];
    if (s.d > 0 && std::abs(z - s.d) > tol) return false;
  }
  return true;
}

// do the hidden pixels of pose i's silhouette all lie behind what is seen (E <= target depth +
// tolerance)? First the whole rectangle against the nearest target depth, then row by row.
bool hidden_behind(const SilhouetteCache& cache, int i, const RangeTables& t, float tol) {
  const SilhouetteCache::PoseSilhouette& ps = cache.pose(i);
  if (ps.rect.empty()) return true;  // off the image: nothing can show it
  const PixelRect& band = t.band;
  {
    const int h = ps.rect.v1 - ps.rect.v0, a = floor_log2(static_cast<unsigned>(h));
    const float* c = t.column_level(a) + (ps.rect.u0 - band.u0);
    const float* r0 = c + static_cast<size_t>(ps.rect.v0 - band.v0) * t.bw;
    const float* r1 = c + static_cast<size_t>(ps.rect.v1 - (1 << a) - band.v0) * t.bw;
    if (range_max2(r0, r1, ps.rect.u1 - ps.rect.u0) <= ps.zmin + tol) return true;
  }
  const SilhouetteCache::Span* spans = cache.spans(i);
  const float* dt = cache.depths(i);
  const uint32_t* row_index = cache.row_depth_index(i);
  const float* row_lo = cache.row_zmin(i);
  const float* row_hi = cache.row_zmax(i);
  for (int r = 0, rows = ps.rect.v1 - ps.rect.v0; r < rows; ++r) {
    const SilhouetteCache::Span sp = spans[r];
    const int w = sp.u1 - sp.u0;
    if (w <= 0) continue;
    const int k = floor_log2(static_cast<unsigned>(w));
    const size_t row = static_cast<size_t>(ps.rect.v0 + r - band.v0) * t.bw;
    const float* lv = t.row_level(k) + row;
    const int a = sp.u0 - band.u0;
    const float emax = std::max(lv[a], lv[a + w - (1 << k)]);
    if (emax <= row_lo[r] + tol) continue;     // every pixel of the row hides the target
    if (emax > row_hi[r] + tol) return false;  // one pixel would see it
    if (row_fails(t.E + row + a, dt + row_index[r], w, tol)) return false;
  }
  return true;
}

}  // namespace

void test_poses(const Observation& obs, const SilhouetteCache& cache,
                const OccupancyOptions& options, const PixelRect& band,
                const std::vector<int>* subset, std::vector<uint8_t>& ok) {
  const float tol = static_cast<float>(options.depth_tolerance);
  const int n = subset ? static_cast<int>(subset->size()) : cache.grid().size();
  auto pose = [&](int j) { return subset ? (*subset)[static_cast<size_t>(j)] : j; };
  for (int j = 0; j < n; ++j) ok[static_cast<size_t>(pose(j))] = 0;
  Scratch& sc = scratch();
  const PixelRect box = gather_seen(obs, sc.seen);
  const bool seen = !sc.seen.empty();
  // a seen pixel outside every silhouette: no pose can be consistent
  if (seen && (box.u0 < band.u0 || box.u1 > band.u1 || box.v0 < band.v0 || box.v1 > band.v1))
    return;
  if (band.empty()) {
    // no pose covers a pixel: each is consistent exactly when nothing is seen
    if (!seen)
      for (int j = 0; j < n; ++j) ok[static_cast<size_t>(pose(j))] = 1;
    return;
  }
  const RangeTables tables = range_tables(obs, cache, band, sc.table);
  for (int j = 0; j < n; ++j) {
    const int i = pose(j);
    if (seen && !covers_seen(cache, i, sc.seen, box, tol)) continue;
    ok[static_cast<size_t>(i)] = hidden_behind(cache, i, tables, tol);
  }
}

std::vector<uint8_t> consistent_poses(const Observation& obs, const SilhouetteCache& cache,
                                      const OccupancyOptions& options) {
  check_occupancy_sizes(obs, cache);
  std::vector<uint8_t> ok(static_cast<size_t>(cache.grid().size()), 0);
  test_poses(obs, cache, options, cache.band(), nullptr, ok);
  return ok;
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

}  // namespace laxray
