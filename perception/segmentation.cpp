#include "laxray/perception/segmentation.hpp"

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

namespace {

// the 4-neighbour offsets: k = 0 right, 1 left, 2 down, 3 up
constexpr int kDu[4] = {1, -1, 0, 0}, kDv[4] = {0, 0, 1, -1};

// 1. foreground: depth in front of the empty shelf, not the target
std::vector<uint8_t> foreground_mask(const std::vector<float>& depth,
                                     const std::vector<float>& empty,
                                     const std::vector<uint8_t>& target, double shelf_tolerance) {
  const size_t n = depth.size();
  std::vector<uint8_t> fg(n, 0);
  for (size_t p = 0; p < n; ++p)
    fg[p] = depth[p] > 0 && !target[p] && empty[p] > 0 && depth[p] < empty[p] - shelf_tolerance;
  return fg;
}

// 2. edges: the largest depth step to a 4-neighbour with depth (any neighbour, foreground or
// not) over edge_threshold, on foreground pixels only
std::vector<uint8_t> depth_edge_mask(const std::vector<float>& depth,
                                     const std::vector<uint8_t>& fg, int W, int H,
                                     double edge_threshold) {
  std::vector<uint8_t> edge(fg.size(), 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      if (!fg[p]) continue;
      for (int k = 0; k < 4; ++k) {
        const int nu = u + kDu[k], nv = v + kDv[k];
        if (nu < 0 || nv < 0 || nu >= W || nv >= H) continue;
        const float dq = depth[static_cast<size_t>(nv) * W + nu];
        if (dq > 0 && std::abs(dq - depth[p]) > edge_threshold) edge[p] = 1;
      }
    }
  return edge;
}

// 3. seeds: components of non-edge foreground pixels (4-connected, by a depth-first flood fill
// from each unvisited pixel in row-major order); region id per pixel (-1: none), sizes[id] its
// pixel count
std::vector<int> seed_regions(const std::vector<uint8_t>& fg, const std::vector<uint8_t>& edge,
                              int W, int H, std::vector<int>& sizes) {
  const size_t n = fg.size();
  std::vector<int> region(n, -1);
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
        const int nu = u + kDu[k], nv = v + kDv[k];
        if (nu < 0 || nv < 0 || nu >= W || nv >= H) continue;
        const size_t q = static_cast<size_t>(nv) * W + nu;
        if (fg[q] && !edge[q] && region[q] < 0) {
          region[q] = id;
          stack.push_back(q);
        }
      }
    }
  }
  return region;
}

// components under min_pixels are no seeds (their pixels are grown over like edge pixels; their
// ids stay allocated)
void drop_small_seeds(std::vector<int>& region, const std::vector<int>& sizes, int min_pixels) {
  for (size_t p = 0; p < region.size(); ++p)
    if (region[p] >= 0 && sizes[static_cast<size_t>(region[p])] < min_pixels) region[p] = -1;
}

// 4. seeded region growing over the remaining foreground, smallest depth step first
// (ties: lower pixel index, then lower region id: deterministic)
void grow_regions(const std::vector<float>& depth, const std::vector<uint8_t>& fg, int W, int H,
                  std::vector<int>& region) {
  const size_t n = fg.size();
  using Item = std::tuple<float, size_t, int>;  // step, pixel, region
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  auto push_neighbours = [&](size_t p) {
    const int u = static_cast<int>(p % W), v = static_cast<int>(p / W);
    for (int k = 0; k < 4; ++k) {
      const int nu = u + kDu[k], nv = v + kDv[k];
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
}

// 5. labels in order of first pixel; small regions dropped, and regions beyond label 255 get
// kNoObject (0)
std::vector<uint8_t> number_regions(const std::vector<int>& region, size_t region_count,
                                    int min_pixels) {
  const size_t n = region.size();
  std::vector<int> final_size(region_count, 0);
  for (size_t p = 0; p < n; ++p)
    if (region[p] >= 0) ++final_size[static_cast<size_t>(region[p])];
  std::vector<int> label_of(region_count, -1);
  int next = 1;
  std::vector<uint8_t> labels(n, kNoObject);
  for (size_t p = 0; p < n; ++p) {
    const int r = region[p];
    if (r < 0 || final_size[static_cast<size_t>(r)] < min_pixels) continue;
    int& l = label_of[static_cast<size_t>(r)];
    if (l < 0) l = next <= 255 ? next++ : 0;
    labels[p] = static_cast<uint8_t>(l);
  }
  return labels;
}

}  // namespace

std::vector<uint8_t> segment_depth_edges(const std::vector<float>& depth,
                                         const std::vector<float>& empty,
                                         const std::vector<uint8_t>& target, int W, int H,
                                         const SegmentationOptions& o) {
  const size_t n = static_cast<size_t>(W) * H;
  if (depth.size() != n || empty.size() != n || target.size() != n)
    throw Error("segmentation: image sizes do not match");
  // the stages 1-5 above, in order (segmentation.hpp); `sizes` per seed component id
  const std::vector<uint8_t> fg = foreground_mask(depth, empty, target, o.shelf_tolerance);
  const std::vector<uint8_t> edge = depth_edge_mask(depth, fg, W, H, o.edge_threshold);
  std::vector<int> sizes;
  std::vector<int> region = seed_regions(fg, edge, W, H, sizes);
  drop_small_seeds(region, sizes, o.min_pixels);
  grow_regions(depth, fg, W, H, region);
  return number_regions(region, sizes.size(), o.min_pixels);
}

}  // namespace laxray
