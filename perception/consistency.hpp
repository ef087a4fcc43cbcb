#pragma once
// The oracle's per-pose consistency test (the rule: perception/occupancy.hpp): which grid
// poses could hide the target behind what an observation shows.
#include <cstdint>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/perception/pose_grid.hpp"

namespace laxray {

struct OccupancyOptions {
  double depth_tolerance = 0.005;  // m; above the 1 mm quantisation of depth PNGs
};
// depth_tolerance (the oracle's key beside the pose grid's, docs/options.md)
const OptionTable<OccupancyOptions>& occupancy_option_table();

// Per-pose consistency test, the core of the oracle. Exact: the rule of occupancy.hpp in float
// arithmetic (a hidden pixel fails when depth > target depth + tolerance, a seen one when |target
// depth - depth| > tolerance), the same set of poses as checking every silhouette pixel
// (tests/test_occupancy.cpp checks it against such a brute force and against the reference).
// Fast: the seen target pixels first (only for poses whose rectangle holds their bounding box),
// then range maxima of the observed depth E (0 on seen target pixels and missing depth), from
// tables built once per observation over the band of image rows and columns any pose reaches:
//   - max E over the pose's rectangle <= its nearest target depth + tolerance: consistent;
//   - else row by row, max E over the row's span <= the row's nearest depth + tolerance: the
//     row hides it; > the row's farthest depth + tolerance: inconsistent; in between: the
//     row's pixels one by one.
// Throws laxray::Error when the depth or target mask does not have the camera's size or the
// cache was built for another camera, shelf or target. No per-pixel validation (that is
// compute_occupancy's); an unvalidated NaN depth counts as missing. Per-thread scratch memory
// is kept between calls; safe to call from several threads at once.
std::vector<uint8_t> consistent_poses(const Observation& obs, const SilhouetteCache& cache,
                                      const OccupancyOptions& options = {});

}  // namespace laxray
