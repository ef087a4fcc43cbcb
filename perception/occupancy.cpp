#include "laxray/perception/occupancy.hpp"

#include <string>
#include <utility>

#include "laxray/base/error.hpp"
#include "laxray/perception/consistency_detail.hpp"
#include "laxray/perception/distribution.hpp"

namespace laxray {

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

Occupancy compute_occupancy(const Observation& obs, const SilhouetteCache& cache,
                            const OccupancyOptions& options) {
  return occupancy_from_poses(cache, validated_consistent_poses(obs, cache, options));
}

}  // namespace laxray
