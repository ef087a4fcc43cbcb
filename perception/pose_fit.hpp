#pragma once
// When no grid pose reproduces an observation exactly (a partially seen target whose true pose
// lies between grid poses, sensor noise), the oracle perception uses the poses that explain it
// best: the fewest violating pixels, counted with the same per-pixel rules as the exact test
// (a seen target pixel not covered or at the wrong depth; a silhouette pixel where the target
// would be seen but is not).
#include <vector>

#include "laxray/perception/occupancy.hpp"

namespace laxray {

// violating pixels of every grid pose, (grid size): the reference the capped counts are tested
// against (tests/test_pose_fit.cpp)
std::vector<int> pose_violations(const Observation& obs, const SilhouetteCache& cache,
                                 const OccupancyOptions& options = {});
// the same counts where they are <= cap, and cap + 1 for every pose with more (each pose's count
// stops there: much faster when the cap is small), (grid size)
std::vector<int> pose_violations_capped(const Observation& obs, const SilhouetteCache& cache,
                                        const OccupancyOptions& options, int cap);
// the counts capped at (their minimum + 1): all that the best-explaining poses need, found with
// a running cap (each pose's count stops at the fewest seen so far)
std::vector<int> pose_violations_to_minimum(const Observation& obs, const SilhouetteCache& cache,
                                            const OccupancyOptions& options);
// pose_violations_capped for `obs`, which equals `parent` (whose capped counts, with the same
// cap, are `parent_counts`) outside `changed`: only the poses meeting the change are counted
// again (every pose when the seen target differs inside it). Equal to pose_violations_capped.
std::vector<int> pose_violations_capped_update(const Observation& obs, const SilhouetteCache& cache,
                                               const OccupancyOptions& options, int cap,
                                               const Observation& parent,
                                               const std::vector<int>& parent_counts,
                                               const PixelRect& changed);

}  // namespace laxray
