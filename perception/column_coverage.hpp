#pragma once
// Column coverage of a set of oracle poses: the silhouettes' pixels per image column, P(x)
// of those poses without the image, and its update when a few poses' flags change (DER-n's
// lookahead).
#include <cstdint>
#include <vector>

#include "laxray/perception/pose_grid.hpp"

namespace laxray {

// The silhouettes' pixels per image column summed over a set of poses, and their total: P(x)
// of those poses is count[x] / total.
struct ColumnCoverage {
  std::vector<int64_t> count;  // (width)
  uint64_t total = 0;
};
// over the poses flagged in `flags` (none flagged: an empty coverage, total 0)
ColumnCoverage column_coverage(const SilhouetteCache& cache, const std::vector<uint8_t>& flags);
// the same for `flags`, from `was` = column_coverage(cache, before): only the poses whose flag
// changed are added or removed (integers: exactly equal to column_coverage(cache, flags))
ColumnCoverage column_coverage_update(const SilhouetteCache& cache, const ColumnCoverage& was,
                                      const std::vector<uint8_t>& before,
                                      const std::vector<uint8_t>& flags);

}  // namespace laxray
