#include "laxray/policies/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <tuple>

#include "laxray/base/error.hpp"

namespace laxray {

void validate_segmentation_options(const SegmentationOptions& o) {
  auto check = [](bool ok, const char* what) {
    if (!ok) throw Error(std::string("segmentation.") + what);
  };
  check(std::isfinite(o.shelf_tolerance) && o.shelf_tolerance >= 0,
        "shelf_tolerance must be a finite number >= 0 (m)");
  check(std::isfinite(o.edge_threshold) && o.edge_threshold > 0,
        "edge_threshold must be a positive finite number (m per pixel)");
  check(o.min_pixels >= 1, "min_pixels must be >= 1");
  check(std::isfinite(o.hue_min) && std::isfinite(o.hue_max) && o.hue_min >= 0 &&
            o.hue_max <= 360 && o.hue_min <= o.hue_max,
        "hue_min and hue_max must satisfy 0 <= hue_min <= hue_max <= 360 (degrees)");
  check(std::isfinite(o.saturation_min) && o.saturation_min >= 0 && o.saturation_min <= 1,
        "saturation_min must be in [0, 1]");
  check(std::isfinite(o.value_min) && o.value_min >= 0 && o.value_min <= 1,
        "value_min must be in [0, 1]");
}

std::vector<uint8_t> segment_target_hsv(const std::vector<uint8_t>& rgb, int W, int H,
                                        const SegmentationOptions& o) {
  const size_t n = static_cast<size_t>(W) * H;
  if (rgb.size() != 3 * n) throw Error("segmentation: colour image size does not match");
  std::vector<uint8_t> mask(n, 0);
  for (size_t p = 0; p < n; ++p) {
    const double r = rgb[3 * p] / 255.0, g = rgb[3 * p + 1] / 255.0, b = rgb[3 * p + 2] / 255.0;
    const double mx = std::max({r, g, b}), mn = std::min({r, g, b}), c = mx - mn;
    if (mx <= 0 || c <= 0) continue;  // grey: no hue
    double hue;
    if (mx == r)
      hue = 60 * std::fmod((g - b) / c + 6, 6.0);
    else if (mx == g)
      hue = 60 * ((b - r) / c + 2);
    else
      hue = 60 * ((r - g) / c + 4);
    const double sat = c / mx;
    mask[p] = hue >= o.hue_min && hue <= o.hue_max && sat >= o.saturation_min && mx >= o.value_min;
  }
  return mask;
}

std::vector<uint8_t> segment_depth_edges(const std::vector<float>& depth,
                                         const std::vector<float>& empty,
                                         const std::vector<uint8_t>& target, int W, int H,
                                         const SegmentationOptions& o) {
  const size_t n = static_cast<size_t>(W) * H;
  if (depth.size() != n || empty.size() != n || target.size() != n)
    throw Error("segmentation: image sizes do not match");
  // 1. foreground: depth in front of the empty shelf, not the target
  std::vector<uint8_t> fg(n, 0);
  for (size_t p = 0; p < n; ++p)
    fg[p] = depth[p] > 0 && !target[p] && empty[p] > 0 && depth[p] < empty[p] - o.shelf_tolerance;
  const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
  // 2. edges: the largest depth step to a 4-neighbour with depth
  std::vector<uint8_t> edge(n, 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      if (!fg[p]) continue;
      for (int k = 0; k < 4; ++k) {
        const int nu = u + du[k], nv = v + dv[k];
        if (nu < 0 || nv < 0 || nu >= W || nv >= H) continue;
        const float dq = depth[static_cast<size_t>(nv) * W + nu];
        if (dq > 0 && std::abs(dq - depth[p]) > o.edge_threshold) edge[p] = 1;
      }
    }
  // 3. seeds: components of non-edge foreground pixels
  std::vector<int> region(n, -1);
  std::vector<int> sizes;
  std::vector<size_t> stack;
  for (size_t s = 0; s < n; ++s) {
    if (!fg[s] || edge[s] || region[s] >= 0) continue;
    const int id = static_cast<int>(sizes.size());
    sizes.push_back(0);
    stack.assign(1, s);
    region[s] = id;
    while (!stack.empty()) {
      const size_t p = stack.back();
      stack.pop_back();
      ++sizes[static_cast<size_t>(id)];
      const int u = static_cast<int>(p % W), v = static_cast<int>(p / W);
      for (int k = 0; k < 4; ++k) {
        const int nu = u + du[k], nv = v + dv[k];
        if (nu < 0 || nv < 0 || nu >= W || nv >= H) continue;
        const size_t q = static_cast<size_t>(nv) * W + nu;
        if (fg[q] && !edge[q] && region[q] < 0) {
          region[q] = id;
          stack.push_back(q);
        }
      }
    }
  }
  for (size_t p = 0; p < n; ++p)
    if (region[p] >= 0 && sizes[static_cast<size_t>(region[p])] < o.min_pixels) region[p] = -1;
  // 4. seeded region growing over the remaining foreground, smallest depth step first
  // (ties: lower pixel index, then lower region id: deterministic)
  using Item = std::tuple<float, size_t, int>;  // step, pixel, region
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  auto push_neighbours = [&](size_t p) {
    const int u = static_cast<int>(p % W), v = static_cast<int>(p / W);
    for (int k = 0; k < 4; ++k) {
      const int nu = u + du[k], nv = v + dv[k];
      if (nu < 0 || nv < 0 || nu >= W || nv >= H) continue;
      const size_t q = static_cast<size_t>(nv) * W + nu;
      if (fg[q] && region[q] < 0) queue.emplace(std::abs(depth[q] - depth[p]), q, region[p]);
    }
  };
  for (size_t p = 0; p < n; ++p)
    if (region[p] >= 0) push_neighbours(p);
  while (!queue.empty()) {
    const auto [step, q, id] = queue.top();
    queue.pop();
    if (region[q] >= 0) continue;
    region[q] = id;
    push_neighbours(q);
  }
  // 5. labels in order of first pixel; small regions dropped
  std::vector<int> final_size(sizes.size(), 0);
  for (size_t p = 0; p < n; ++p)
    if (region[p] >= 0) ++final_size[static_cast<size_t>(region[p])];
  std::vector<int> label_of(sizes.size(), -1);
  int next = 1;
  std::vector<uint8_t> labels(n, kNoObject);
  for (size_t p = 0; p < n; ++p) {
    const int r = region[p];
    if (r < 0 || final_size[static_cast<size_t>(r)] < o.min_pixels) continue;
    int& l = label_of[static_cast<size_t>(r)];
    if (l < 0) l = next <= 255 ? next++ : 0;
    labels[p] = static_cast<uint8_t>(l);
  }
  return labels;
}

}  // namespace laxray
