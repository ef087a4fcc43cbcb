#pragma once
// The exact occupancy oracle (paper §IV-A): the distribution of pixels the hidden target can
// occupy, over a uniform grid of target poses on the shelf floor, computed from an observation
// alone (depth, target mask, camera, shelf, target shape) so that it runs on a real camera's
// images and on DER-n's predicted observations.
//
// A grid pose is consistent with an observation when the target placed there would leave the
// depth image unchanged (within `depth_tolerance`), i.e. on every pixel of its silhouette:
//   - where the target is not seen: it is hidden, depth >= observed depth - tolerance;
//   - where the target is seen: the silhouette covers the pixel and its depth is within
//     tolerance of the observed depth;
// and every seen target pixel is covered. Missing depth (0) puts no constraint on a pixel that
// is not seen as target (the sensor saw nothing there, so it may hide the target), and on a
// target pixel only requires coverage.
// The distribution is the normalised sum of the silhouettes (target rendered alone) of the
// consistent poses. When no pose is consistent (sensor noise, segmentation errors) it falls
// back to all grid poses and reports consistent_poses = 0.
//
// Against the reference (privileged/reference_oracle.hpp: render the whole scene with the
// target moved to each pose, compare every pixel), which decides the same thing from renders:
// the silhouettes here come from the analytic ray/prism intersection (double, rounded to
// float), the reference's from Embree's float triangle meshes, so a pixel whose centre lies
// within ~1e-6 px of a silhouette edge, or a depth difference within ~1e-6 m of the tolerance,
// may be decided differently: a tie within the depth tolerance. None occurs in the tests, which
// require the same poses. Missing depth cannot differ on rendered scenes: the shelf encloses
// every pose, so no silhouette pixel is a no-return pixel of a render.
//
// The parts, one file each: pose_grid.hpp (the poses and their silhouettes), consistency.hpp
// (the per-pose test), consistency_update.hpp (its incremental update), column_coverage.hpp
// (P(x) of a set of poses), distribution.hpp (the 1D collapse, history and entropy); this
// file: the distribution of the consistent poses and the whole oracle.
#include <cstdint>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/base/shelf.hpp"
#include "laxray/perception/column_coverage.hpp"
#include "laxray/perception/consistency.hpp"
#include "laxray/perception/pose_grid.hpp"

namespace laxray {

struct Occupancy {
  int width = 0, height = 0;
  int total_poses = 0, consistent_poses = 0;
  std::vector<uint8_t> consistent;  // (total_poses) 1 = consistent (or best-explaining, when
                                    // the perception fell back to those)
  std::vector<uint8_t> exact;       // (total_poses) the exact test's flags before any fallback
                                    // (the oracle perception only; empty otherwise): what an
                                    // incremental update (consistent_poses_update) starts from
  // violating pixels per pose, capped at violations_cap + 1 (pose_fit.hpp), when the oracle
  // perception needed them (no exact fit); empty otherwise
  std::vector<int> violations;
  int violations_cap = -1;
  // column coverage of the poses in `exact` (the oracle's lookahead only; empty otherwise)
  ColumnCoverage exact_coverage;
  std::vector<double> p2d;  // (height x width) sums to 1
  std::vector<double> p1d;  // (width) P(x) = sum over y of p2d
  double entropy = 0;       // entropy of p1d (natural log)
};

// occupancy_from_poses without the image: p1d = coverage.count / coverage.total (the same
// values up to rounding: the column counts are summed as integers first), counts and flags,
// p2d left empty (DER-n's lookahead uses P(x) only). `coverage` must be
// column_coverage(cache, consistent). Unlike occupancy_from_poses, an empty set of poses gives
// an all-zero P(x) (no fallback to every pose).
Occupancy occupancy_columns_from_poses(const SilhouetteCache& cache,
                                       std::vector<uint8_t> consistent,
                                       const ColumnCoverage& coverage);
// the distribution of a set of consistent poses (shared by the fast and the reference oracle):
// p2d = coverage count / total coverage, p1d = collapse_columns(p2d) (bit for bit), entropy of
// p1d; `consistent` must hold one flag per grid pose (laxray::Error otherwise)
Occupancy occupancy_from_poses(const SilhouetteCache& cache, std::vector<uint8_t> consistent);
// both steps; validates the observation (validate_observation's checks, with its messages; the
// per-pixel depth scan vectorised), the tolerance (finite, >= 0) and that the cache matches it
Occupancy compute_occupancy(const Observation& obs, const SilhouetteCache& cache,
                            const OccupancyOptions& options = {});

}  // namespace laxray
