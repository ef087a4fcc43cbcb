#pragma once
// The consistency test's pieces the oracle's own files share (not installed: the oracle's API is
// consistent_poses (consistency.hpp), compute_occupancy (occupancy.hpp), the incremental update
// (consistency_update.hpp) and OraclePerception (perception.hpp)).
#include <vector>

#include "laxray/perception/consistency.hpp"

namespace laxray {

// The exact test of the poses `subset` (all poses when null) into `ok` (one flag per grid pose;
// flags of other poses are left as they are). `band` must hold every tested pose's rectangle:
// the range-maximum tables are built over it only. consistent_poses and the incremental update
// (consistency_update.hpp) both run it; no size checks (theirs).
void test_poses(const Observation& obs, const SilhouetteCache& cache,
                const OccupancyOptions& options, const PixelRect& band,
                const std::vector<int>* subset, std::vector<uint8_t>& ok);
// Throws laxray::Error when the depth or target mask does not have the camera's size or the
// cache was built for another camera, shelf or target.
void check_occupancy_sizes(const Observation& obs, const SilhouetteCache& cache);
// compute_occupancy's validation and the exact test, without the distribution
std::vector<uint8_t> validated_consistent_poses(const Observation& obs,
                                                const SilhouetteCache& cache,
                                                const OccupancyOptions& options = {});

}  // namespace laxray
