#pragma once
// The oracle's target poses (a uniform grid on the shelf floor) and their silhouettes: the
// target rendered alone at each pose, computed once per camera, shelf and target (the oracle
// itself: perception/occupancy.hpp).
#include <cstdint>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/base/options.hpp"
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

// nx, nz, nrot (the oracle's keys of a scenario file and of plan's set-up, docs/options.md)
const OptionTable<PoseGrid>& pose_grid_table();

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

}  // namespace laxray
