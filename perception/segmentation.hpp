#pragma once
// Segmentation of a real RGB-D frame into what a policy sees (observation.hpp), for
// `laxray plan` when no segmentation is given (paper §VI-C: a gradient-based edge detector on
// depth, the target by HSV thresholding of its colour).
//
// Occluders, from depth alone:
//   1. shelf: a pixel whose depth lies within shelf_tolerance of the empty shelf's depth (or
//      beyond it) shows a shelf board, not an object; missing depth (0) is no object either;
//   2. edges: a foreground pixel is an edge pixel when the depth gradient (the largest absolute
//      difference to a 4-neighbour with depth) exceeds edge_threshold metres per pixel;
//   3. seeds: 4-connected components of the non-edge foreground pixels; components under
//      min_pixels are not seeds;
//   4. growing: every other foreground pixel joins the 4-neighbouring region with the smallest
//      depth difference (seeded region growing, smallest difference first), so masks keep their
//      edges and grazing top faces join the face below them;
//   5. labels 1, 2, ... in the order of each region's first pixel (row-major); regions beyond
//      255, and regions that end up under min_pixels, are dropped.
// The target: pixels whose colour is within the HSV box (hue in degrees [0, 360), saturation and
// value in [0, 1]); they are excluded from the occluders. Without a colour image no target is
// seen. Known limits: two objects touching at the same depth are one region; a region broken by
// an occluder in front is two labels (each pushed on its own).
#include <cstdint>
#include <vector>

#include "laxray/base/observation.hpp"

namespace laxray {

struct SegmentationOptions {
  double shelf_tolerance = 0.008;  // m
  double edge_threshold = 0.015;   // m per pixel
  int min_pixels = 20;
  // the target's colour: the generator's target green is hue 131, saturation 0.85
  double hue_min = 90, hue_max = 170;  // degrees
  double saturation_min = 0.45;
  double value_min = 0.12;
};

// labels (height x width) of the occluders from depth; `target_mask` pixels are left out.
// `empty_depth` is empty_shelf_depth(camera, shelf).
std::vector<uint8_t> segment_depth_edges(const std::vector<float>& depth,
                                         const std::vector<float>& empty_depth,
                                         const std::vector<uint8_t>& target_mask, int width,
                                         int height, const SegmentationOptions& options = {});

// 1 where an RGB pixel (height x width x 3) lies in the options' HSV box
std::vector<uint8_t> segment_target_hsv(const std::vector<uint8_t>& rgb, int width, int height,
                                        const SegmentationOptions& options = {});

// Throws laxray::Error naming the field when an option is out of range.
void validate_segmentation_options(const SegmentationOptions& options);

}  // namespace laxray
