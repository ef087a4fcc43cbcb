#pragma once
// The learned perception's view of an observation: depth and target mask reduced to the
// network's input size, and the network's output brought back to the camera's image. One
// definition, used both when the dataset is written (tools/dataset.cpp) and when the model runs
// (perception/fcn_perception.cpp), so training and inference see identical inputs.
//
// Output pixel (r, c) of an (H x W) reduction of an (h x w) image covers the source block of
// rows [r h / H, (r + 1) h / H) and columns [c w / W, (c + 1) w / W) (integer division; 2 x 2
// blocks for 256 -> 128). Requires h >= H and w >= W.
#include <cstdint>
#include <vector>

#include "laxray/base/observation.hpp"

namespace laxray {

constexpr int kNetInputChannels = 2;  // depth (m, 0 = missing), target mask (0 / 1)

// (2 x H x W) channel-major: the nearest valid depth of each block (0 when the whole block is
// missing: the nearest surface keeps thin occluders' edges) and whether any pixel of the block
// is seen target. Throws laxray::Error when the observation is smaller than H x W.
std::vector<float> net_input(const Observation& obs, int out_width, int out_height);

// (H x W) block sums of an (h x w) map: the distribution at the network's resolution
std::vector<double> reduce_sum(const std::vector<double>& map, int width, int height, int out_width,
                               int out_height);

// (h x w) map from an (H x W) one: every source pixel takes its block's value divided by the
// block's pixel count (mass preserving, the inverse of reduce_sum for uniform blocks)
std::vector<double> expand_blocks(const std::vector<float>& map, int out_width, int out_height,
                                  int width, int height);

}  // namespace laxray
