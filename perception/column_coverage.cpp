// Column coverage of a set of oracle poses (column_coverage.hpp): P(x) of those poses without the
// image, and its update when a few poses' flags change (DER-n's lookahead).
#include "laxray/perception/column_coverage.hpp"

#include <utility>

namespace laxray {

namespace {

// add (sign +1) or remove (-1) one pose's silhouette from a column coverage
void add_coverage(const SilhouetteCache& cache, int i, int sign, ColumnCoverage& c) {
  const SilhouetteCache::PoseSilhouette& ps = cache.pose(i);
  const SilhouetteCache::Span* spans = cache.spans(i);
  // a difference array over the columns: +1 at each row span's start, -1 at its end
  for (int k = 0, rows = ps.rect.v1 - ps.rect.v0; k < rows; ++k) {
    c.count[static_cast<size_t>(spans[k].u0)] += sign;
    c.count[static_cast<size_t>(spans[k].u1)] -= sign;
  }
  c.total += sign > 0 ? ps.pixel_count : -static_cast<uint64_t>(ps.pixel_count);
}

// the difference array's prefix sums: the coverage per column
ColumnCoverage from_differences(ColumnCoverage d) {
  int64_t run = 0;
  for (size_t u = 0; u + 1 < d.count.size(); ++u) d.count[u] = run += d.count[u];
  d.count.pop_back();
  return d;
}

}  // namespace

ColumnCoverage column_coverage(const SilhouetteCache& cache, const std::vector<uint8_t>& flags) {
  ColumnCoverage d;
  d.count.assign(static_cast<size_t>(cache.camera().width) + 1, 0);
  for (int i = 0; i < cache.grid().size(); ++i)
    if (flags[static_cast<size_t>(i)]) add_coverage(cache, i, +1, d);
  return from_differences(std::move(d));
}

ColumnCoverage column_coverage_update(const SilhouetteCache& cache, const ColumnCoverage& was,
                                      const std::vector<uint8_t>& before,
                                      const std::vector<uint8_t>& flags) {
  ColumnCoverage d;
  d.count.assign(static_cast<size_t>(cache.camera().width) + 1, 0);
  for (int i = 0; i < cache.grid().size(); ++i) {
    const bool a = before[static_cast<size_t>(i)] != 0, b = flags[static_cast<size_t>(i)] != 0;
    if (a != b) add_coverage(cache, i, b ? +1 : -1, d);
  }
  ColumnCoverage change = from_differences(std::move(d));
  for (size_t u = 0; u < change.count.size(); ++u) change.count[u] += was.count[u];
  change.total += was.total;
  return change;
}

}  // namespace laxray
