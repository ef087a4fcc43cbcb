#include "laxray/perception/net_input.hpp"

#include <algorithm>
#include <string>

#include "laxray/base/error.hpp"

namespace laxray {

namespace {

// first source index of block i of n over a length of `size`
inline int block_start(int i, int size, int n) {
  return static_cast<int>(static_cast<int64_t>(i) * size / n);
}

void check_sizes(int width, int height, int out_width, int out_height) {
  if (out_width < 1 || out_height < 1 || width < out_width || height < out_height)
    throw Error("learned perception: a " + std::to_string(width) + "x" + std::to_string(height) +
                " image cannot be reduced to the network's " + std::to_string(out_width) + "x" +
                std::to_string(out_height) + " input");
}

}  // namespace

std::vector<float> net_input(const Observation& obs, int out_width, int out_height) {
  const int w = obs.width(), h = obs.height();
  check_sizes(w, h, out_width, out_height);
  const size_t plane = static_cast<size_t>(out_width) * out_height;
  std::vector<float> out(kNetInputChannels * plane, 0.0f);
  // per block: the nearest non-missing depth, and whether the target is seen in it
  for (int r = 0; r < out_height; ++r) {
    const int v0 = block_start(r, h, out_height), v1 = block_start(r + 1, h, out_height);
    for (int c = 0; c < out_width; ++c) {
      const int u0 = block_start(c, w, out_width), u1 = block_start(c + 1, w, out_width);
      float nearest = 0;
      uint8_t seen = 0;
      for (int v = v0; v < v1; ++v)
        for (int u = u0; u < u1; ++u) {
          const size_t i = static_cast<size_t>(v) * w + u;
          const float d = obs.depth[i];
          if (d > 0 && (nearest == 0 || d < nearest)) nearest = d;
          seen |= obs.target_mask[i];
        }
      out[static_cast<size_t>(r) * out_width + c] = nearest;
      out[plane + static_cast<size_t>(r) * out_width + c] = seen ? 1.0f : 0.0f;
    }
  }
  return out;
}

std::vector<double> reduce_sum(const std::vector<double>& map, int width, int height, int out_width,
                               int out_height) {
  check_sizes(width, height, out_width, out_height);
  std::vector<double> out(static_cast<size_t>(out_width) * out_height, 0.0);
  // every source pixel adds into the block that holds it
  std::vector<int> col_block(static_cast<size_t>(width));
  for (int c = 0; c < out_width; ++c)
    for (int u = block_start(c, width, out_width); u < block_start(c + 1, width, out_width); ++u)
      col_block[static_cast<size_t>(u)] = c;
  for (int r = 0; r < out_height; ++r)
    for (int v = block_start(r, height, out_height); v < block_start(r + 1, height, out_height);
         ++v)
      for (int u = 0; u < width; ++u)
        out[static_cast<size_t>(r) * out_width + col_block[static_cast<size_t>(u)]] +=
            map[static_cast<size_t>(v) * width + u];
  return out;
}

std::vector<double> expand_blocks(const std::vector<float>& map, int out_width, int out_height,
                                  int width, int height) {
  check_sizes(width, height, out_width, out_height);
  std::vector<double> out(static_cast<size_t>(width) * height, 0.0);
  for (int r = 0; r < out_height; ++r) {
    const int v0 = block_start(r, height, out_height), v1 = block_start(r + 1, height, out_height);
    for (int c = 0; c < out_width; ++c) {
      const int u0 = block_start(c, width, out_width), u1 = block_start(c + 1, width, out_width);
      const double value =
          map[static_cast<size_t>(r) * out_width + c] / (static_cast<double>(v1 - v0) * (u1 - u0));
      for (int v = v0; v < v1; ++v)
        std::fill(out.begin() + static_cast<long>(v) * width + u0,
                  out.begin() + static_cast<long>(v) * width + u1, value);
    }
  }
  return out;
}

}  // namespace laxray
