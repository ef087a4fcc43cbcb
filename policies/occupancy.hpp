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
// Against the reference (engine/observe.hpp: render the whole scene with the target moved to
// each pose, compare every pixel), which decides the same thing from renders: the silhouettes
// here come from the analytic ray/prism intersection (double, rounded to float), the
// reference's from Embree's float triangle meshes, so a pixel whose centre lies within ~1e-6 px
// of a silhouette edge, or a depth difference within ~1e-6 m of the tolerance, may be decided
// differently: a tie within the depth tolerance. None occurs in the tests, which require the
// same poses. Missing depth cannot differ on rendered scenes: the shelf encloses every pose, so
// no silhouette pixel is a no-return pixel of a render.
#include <cstdint>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/base/shelf.hpp"

namespace laxray {

// Target poses: nx translations along x, nz along z, nrot rotations about the vertical axis;
// pose index = (rot * nz + iz) * nx + ix. With r the radius of the target's footprint's
// circumscribed circle, x spans [-width/2 + r, width/2 - r] and z spans [r, depth - r] (every
// rotation then stays inside the walls); rotations are k * pi / nrot (a cuboid's footprint
// repeats after pi). With the default straight-ahead camera these are the camera's x and z
// axes, as in the paper.
struct PoseGrid {
  int nx = 17, nz = 22, nrot = 8;
  int size() const { return nx * nz * nrot; }
};

struct TargetPose {
  double x = 0, z = 0, yaw = 0;
};
TargetPose grid_pose(const PoseGrid& grid, const Shelf& shelf, const TargetShape& target,
                     int index);

// Silhouettes of the target rendered alone at every grid pose: per pose, one span of pixels
// per image row (a convex prism's silhouette is convex) and the depth of each covered pixel.
// Depends only on camera, shelf, target and grid: build it once, share it (read-only) between
// threads and reuse it for every observation of the same set-up.
class SilhouetteCache {
 public:
  SilhouetteCache(const Camera& camera, const Shelf& shelf, const TargetShape& target,
                  const PoseGrid& grid);

  struct PoseSilhouette {
    PixelRect rect;         // bounding pixel rectangle
    float zmin = 0;         // nearest depth of the silhouette
    float zmax = 0;         // farthest depth of the silhouette
    uint32_t span_offset;   // first row span in spans_ (rows rect.v0 .. rect.v1 - 1)
    uint32_t depth_offset;  // first covered pixel's depth in depths_
    uint32_t pixel_count;   // covered pixels
  };
  struct Span {
    int16_t u0, u1;  // covered pixels [u0, u1) of a row; u0 == u1 when the row is empty
  };

  const PoseGrid& grid() const { return grid_; }
  const Camera& camera() const { return camera_; }
  const Shelf& shelf() const { return shelf_; }
  const TargetShape& target() const { return target_; }
  const PoseSilhouette& pose(int i) const { return poses_[static_cast<size_t>(i)]; }
  const Span* spans(int i) const {
    return spans_.data() + poses_[static_cast<size_t>(i)].span_offset;
  }
  const float* depths(int i) const {
    return depths_.data() + poses_[static_cast<size_t>(i)].depth_offset;
  }
  // per row of a pose's rectangle (rows rect.v0 .. rect.v1 - 1, parallel to spans(i)): the
  // nearest and farthest depth of the row's span (+inf / -inf for an empty row) and the index of
  // the row's first covered pixel in depths(i)
  const float* row_zmin(int i) const {
    return row_zmin_.data() + poses_[static_cast<size_t>(i)].span_offset;
  }
  const float* row_zmax(int i) const {
    return row_zmax_.data() + poses_[static_cast<size_t>(i)].span_offset;
  }
  const uint32_t* row_depth_index(int i) const {
    return row_depth_.data() + poses_[static_cast<size_t>(i)].span_offset;
  }
  // the union of every pose's rectangle (no silhouette pixel lies outside it) and the widest
  // row span of any pose
  const PixelRect& band() const { return band_; }
  int max_span_width() const { return max_span_; }
  int max_rect_height() const { return max_rect_height_; }
  // does this cache describe the observation's camera, shelf and target?
  bool matches(const Observation& obs) const;

 private:
  Camera camera_;
  Shelf shelf_;
  TargetShape target_;
  PoseGrid grid_;
  std::vector<PoseSilhouette> poses_;       // (grid size)
  std::vector<Span> spans_;                 // (sum of rect heights)
  std::vector<float> depths_;               // (sum of covered pixels)
  std::vector<float> row_zmin_, row_zmax_;  // (sum of rect heights) parallel to spans_
  std::vector<uint32_t> row_depth_;         // (sum of rect heights) parallel to spans_
  PixelRect band_;
  int max_span_ = 0, max_rect_height_ = 0;
};

struct OccupancyOptions {
  double depth_tolerance = 0.005;  // m; above the 1 mm quantisation of depth PNGs
};

// The silhouettes' pixels per image column summed over a set of poses, and their total: P(x)
// of those poses is count[x] / total.
struct ColumnCoverage {
  std::vector<int64_t> count;  // (width)
  uint64_t total = 0;
};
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

// Per-pose consistency test, the core of the oracle. Exact: the rule above in float arithmetic
// (a hidden pixel fails when depth > target depth + tolerance, a seen one when
// |target depth - depth| > tolerance), the same set of poses as checking every silhouette pixel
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
// What a change confined to the pixel rectangle `changed` can affect, between `obs` and
// `parent` (equal outside it): the poses whose screen rectangle holds a pixel that differs (no
// other pose's silhouette sees one), the union of their rectangles, and whether the seen target
// differs (then every pose's coverage rule changes).
struct ChangedPoses {
  std::vector<int> poses;
  PixelRect band{0, 0, 0, 0};
  bool target_changed = false;
};
ChangedPoses poses_meeting_change(const Observation& obs, const Observation& parent,
                                  const SilhouetteCache& cache, const PixelRect& changed);

// The same flags for `obs`, an observation that equals `parent` outside the pixel rectangle
// `changed` (DER-n's predicted observations: a push changes a few columns), given the parent's
// flags: only the poses whose rectangle meets `changed` are tested again; every pose when the
// seen target differs inside it. Equal to consistent_poses(obs, ...) pose for pose (tested).
std::vector<uint8_t> consistent_poses_update(const Observation& obs, const SilhouetteCache& cache,
                                             const OccupancyOptions& options,
                                             const Observation& parent,
                                             const std::vector<uint8_t>& parent_flags,
                                             const PixelRect& changed);
// over the poses flagged in `flags` (none flagged: an empty coverage, total 0)
ColumnCoverage column_coverage(const SilhouetteCache& cache, const std::vector<uint8_t>& flags);
// the same for `flags`, from `was` = column_coverage(cache, before): only the poses whose flag
// changed are added or removed (integers: exactly equal to column_coverage(cache, flags))
ColumnCoverage column_coverage_update(const SilhouetteCache& cache, const ColumnCoverage& was,
                                      const std::vector<uint8_t>& before,
                                      const std::vector<uint8_t>& flags);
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
// compute_occupancy's validation and the exact test, without the distribution
std::vector<uint8_t> validated_consistent_poses(const Observation& obs,
                                                const SilhouetteCache& cache,
                                                const OccupancyOptions& options = {});

}  // namespace laxray
