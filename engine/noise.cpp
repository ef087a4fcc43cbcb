#include "laxray/engine/noise.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

#include "laxray/base/error.hpp"
#include "laxray/base/rng.hpp"

namespace laxray {

namespace {

// stream components
enum : uint64_t { kCamera = 1, kDropout = 2, kDepth = 3, kMerge = 4, kSplit = 5 };

uint64_t noise_stream(const NoiseModel& m, uint64_t rollout_key, int step, uint64_t component) {
  return stream_key(m.seed, {0x6E6F697365ull, rollout_key, static_cast<uint64_t>(step), component});
}

double gaussian(Rng& rng) {
  const double u1 = 1.0 - rng.uniform();  // (0, 1]
  const double u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

const OptionTable<NoiseModel>& noise_option_table() {
  using N = NoiseModel;
  static const OptionTable<N> table = [] {
    OptionTable<N> t;
    t.seed("seed", &N::seed, "base seed of the noise streams (keyed by rollout, step, part)")
        .real("depth_sigma_base", &N::depth_sigma_base, closed(0, 1), "m; depth noise at z = 0")
        .real("depth_sigma_quadratic", &N::depth_sigma_quadratic, closed(0, 1),
              "1/m; depth noise grows with z^2")
        .real("dropout_edge_probability", &N::dropout_edge_probability, closed(0, 1),
              "missing depth near depth edges")
        .real("dropout_probability", &N::dropout_probability, closed(0, 1),
              "missing depth elsewhere")
        .integer("dropout_edge_radius", &N::dropout_edge_radius, closed(0, 32),
                 "pixels; the reach of an edge")
        .real("dropout_edge_threshold", &N::dropout_edge_threshold, closed(0, 10),
              "m; a depth step that is an edge")
        .real("merge_probability", &N::merge_probability, closed(0, 1),
              "two touching masks become one")
        .real("split_probability", &N::split_probability, closed(0, 1), "a mask is cut in two")
        .integer("erode_pixels", &N::erode_pixels, closed(0, 32),
                 "boundary layers every mask loses")
        .real("camera_position_sigma", &N::camera_position_sigma, closed(0, 1),
              "m; calibration error per axis, once per rollout")
        .real("camera_angle_sigma_deg", &N::camera_angle_sigma_deg, closed(0, 45),
              "degrees; calibration error of yaw and pitch");
    return t;
  }();
  return table;
}

bool NoiseModel::enabled() const {
  return depth_sigma_base > 0 || depth_sigma_quadratic > 0 || dropout_edge_probability > 0 ||
         dropout_probability > 0 || merge_probability > 0 || split_probability > 0 ||
         erode_pixels > 0 || jitters_camera();
}

Camera jitter_camera(const Camera& c, const NoiseModel& m, uint64_t rollout_key) {
  Camera out = c;
  if (!m.jitters_camera()) return out;
  Rng rng(noise_stream(m, rollout_key, 0, kCamera));
  for (double& p : out.position) p += m.camera_position_sigma * gaussian(rng);
  out.yaw_deg += m.camera_angle_sigma_deg * gaussian(rng);
  out.pitch_deg += m.camera_angle_sigma_deg * gaussian(rng);
  return out;
}

namespace {

// the 4-neighbour offsets: k = 0 right, 1 left, 2 down, 3 up
constexpr int kDu[4] = {1, -1, 0, 0}, kDv[4] = {0, 0, 1, -1};

// an observation's image grid (row-major, pixel p = v * W + u), shared by every noise stage
struct PixelGrid {
  int W, H;
  size_t n;  // W * H pixels

  // the k-th 4-neighbour q of pixel p; false (q untouched) when it lies outside the image
  bool neighbour(size_t p, int k, size_t& q) const {
    const int u = static_cast<int>(p % W) + kDu[k], v = static_cast<int>(p / W) + kDv[k];
    if (u < 0 || v < 0 || u >= W || v >= H) return false;
    q = static_cast<size_t>(v) * W + u;
    return true;
  }
};

// city-block distance of every pixel to an edge pixel of `depth` (one with a 4-neighbour step
// over `threshold`), by a breadth-first sweep of `radius` rings; farther pixels keep 1 << 20
std::vector<int> edge_distance(const std::vector<float>& depth, const PixelGrid& g,
                               double threshold, int radius) {
  std::vector<int> dist(g.n, 1 << 20);  // city-block distance to an edge pixel
  std::vector<size_t> frontier;
  for (size_t p = 0; p < g.n; ++p)
    for (int k = 0; k < 4; ++k) {
      size_t q;
      if (g.neighbour(p, k, q) && std::abs(depth[p] - depth[q]) > threshold) {
        dist[p] = 0;
        frontier.push_back(p);
        break;
      }
    }
  for (int r = 1; r <= radius; ++r) {
    std::vector<size_t> next;
    for (size_t p : frontier)
      for (int k = 0; k < 4; ++k) {
        size_t q;
        if (g.neighbour(p, k, q) && dist[q] > r) {
          dist[q] = r;
          next.push_back(q);
        }
      }
    frontier.swap(next);
  }
  return dist;
}

// dropout: near depth edges of the true depth, and anywhere (one draw per pixel, in pixel
// order, whatever its probability)
void apply_dropout(Observation& obs, const NoiseModel& m, const PixelGrid& g, uint64_t key,
                   int step) {
  const std::vector<int> dist =
      edge_distance(obs.depth, g, m.dropout_edge_threshold, m.dropout_edge_radius);
  Rng rng(noise_stream(m, key, step, kDropout));
  for (size_t p = 0; p < g.n; ++p) {
    const double prob =
        dist[p] <= m.dropout_edge_radius ? m.dropout_edge_probability : m.dropout_probability;
    if (rng.uniform() < prob) obs.depth[p] = 0;
  }
}

// depth noise growing with depth^2 (pixels without depth stay without, and draw nothing)
void apply_depth_noise(Observation& obs, const NoiseModel& m, const PixelGrid& g, uint64_t key,
                       int step) {
  Rng rng(noise_stream(m, key, step, kDepth));
  for (size_t p = 0; p < g.n; ++p) {
    const double z = obs.depth[p];
    if (!(z > 0)) continue;
    const double sigma = m.depth_sigma_base + m.depth_sigma_quadratic * z * z;
    obs.depth[p] = static_cast<float>(std::max(1e-3, z + sigma * gaussian(rng)));
  }
}

// every pair (lower, higher) of different labels on 4-neighbouring pixels, in ascending order
// (the order the merge draws follow)
std::set<std::pair<int, int>> touching_label_pairs(const std::vector<uint8_t>& labels,
                                                   const PixelGrid& g) {
  std::set<std::pair<int, int>> pairs;
  for (size_t p = 0; p < g.n; ++p) {
    if (labels[p] == kNoObject) continue;
    for (int k = 0; k < 4; k += 2) {  // right and down neighbours cover every pair
      size_t q;
      if (g.neighbour(p, k, q) && labels[q] != kNoObject && labels[q] != labels[p])
        pairs.insert({std::min(labels[p], labels[q]), std::max(labels[p], labels[q])});
    }
  }
  return pairs;
}

// the root of label a in the union-find forest `root` (a root is its own parent)
int find_root(const std::vector<int>& root, int a) {
  while (root[static_cast<size_t>(a)] != a) a = root[static_cast<size_t>(a)];
  return a;
}

// merge touching neighbours (union-find over labels, pairs in ascending order, one draw per
// pair): the higher root takes the lower, and every pixel takes its label's root
void apply_merge(Observation& obs, const NoiseModel& m, const PixelGrid& g, uint64_t key,
                 int step) {
  const std::set<std::pair<int, int>> pairs = touching_label_pairs(obs.labels, g);
  std::vector<int> root(256);
  std::iota(root.begin(), root.end(), 0);
  Rng rng(noise_stream(m, key, step, kMerge));
  for (const auto& [a, b] : pairs)
    if (rng.uniform() < m.merge_probability) {
      const int ra = find_root(root, a), rb = find_root(root, b);
      root[static_cast<size_t>(std::max(ra, rb))] = std::min(ra, rb);
    }
  for (uint8_t& l : obs.labels)
    if (l != kNoObject) l = static_cast<uint8_t>(find_root(root, l));
}

// per label (256 entries): the first and last column its mask covers; u_max < 0 for a label
// no pixel carries
struct LabelColumns {
  std::vector<int> u_min, u_max;
};

LabelColumns label_columns(const std::vector<uint8_t>& labels, const PixelGrid& g) {
  LabelColumns c{std::vector<int>(256, g.W), std::vector<int>(256, -1)};
  for (size_t p = 0; p < g.n; ++p) {
    const uint8_t l = labels[p];
    if (l == kNoObject) continue;
    c.u_min[l] = std::min(c.u_min[l], static_cast<int>(p % g.W));
    c.u_max[l] = std::max(c.u_max[l], static_cast<int>(p % g.W));
  }
  return c;
}

// which labels are cut, and where: two draws (cut?, where) per label in use, in label order;
// a cut label l gets the highest unused label as new_label[l] (0: not cut), which is in use
// from then on (u_max 0), and u_min[l] becomes the cut's column; the cuts stop when the unused
// labels run out
std::vector<int> draw_split_cuts(LabelColumns& c, const NoiseModel& m, Rng& rng) {
  std::vector<int>& u_min = c.u_min;
  std::vector<int>& u_max = c.u_max;
  std::vector<int> new_label(256, 0);
  int free_label = 255;
  for (int l = 1; l < 256; ++l) {
    if (u_max[l] < 0) continue;
    const bool split = rng.uniform() < m.split_probability;
    const double t = rng.uniform();
    if (!split || u_max[l] - u_min[l] < 3) continue;
    while (free_label > 0 && u_max[free_label] >= 0) --free_label;
    if (free_label <= 0) break;
    const double w = u_max[l] - u_min[l];
    new_label[l] = free_label;
    u_min[l] = static_cast<int>(std::lround(u_min[l] + w * (0.25 + 0.5 * t)));  // the cut
    u_max[free_label] = 0;                                                      // taken
    --free_label;
  }
  return new_label;
}

// split masks at a column of their middle half: the pixels right of the cut take the new label
void apply_split(Observation& obs, const NoiseModel& m, const PixelGrid& g, uint64_t key,
                 int step) {
  LabelColumns c = label_columns(obs.labels, g);
  Rng rng(noise_stream(m, key, step, kSplit));
  const std::vector<int> new_label = draw_split_cuts(c, m, rng);
  const std::vector<int>& cut = c.u_min;
  for (size_t p = 0; p < g.n; ++p) {
    const uint8_t l = obs.labels[p];
    if (l != kNoObject && new_label[l] && static_cast<int>(p % g.W) > cut[l])
      obs.labels[p] = static_cast<uint8_t>(new_label[l]);
  }
}

// erosion of every mask, erode_pixels layers: a pixel leaves its mask when a 4-neighbour inside
// the image is outside it (read from a copy, so each pass removes one layer)
void apply_erosion(Observation& obs, const NoiseModel& m, const PixelGrid& g) {
  for (int it = 0; it < m.erode_pixels; ++it) {
    const std::vector<uint8_t> labels = obs.labels, target = obs.target_mask;
    for (size_t p = 0; p < g.n; ++p)
      for (int k = 0; k < 4; ++k) {
        size_t q;
        if (!g.neighbour(p, k, q)) continue;
        if (labels[p] != kNoObject && labels[q] != labels[p]) obs.labels[p] = kNoObject;
        if (target[p] && !target[q]) obs.target_mask[p] = 0;
      }
  }
}

}  // namespace

// the stages in a fixed order, each drawing from its own stream and skipped (no draws) when
// off: dropout finds the edges of the true depth before depth noise blurs them, and erosion
// works on the merged and split masks
void apply_observation_noise(Observation& obs, const NoiseModel& m, uint64_t key, int step) {
  const PixelGrid g{obs.width(), obs.height(), obs.pixels()};
  if (m.dropout_edge_probability > 0 || m.dropout_probability > 0)
    apply_dropout(obs, m, g, key, step);
  if (m.depth_sigma_base > 0 || m.depth_sigma_quadratic > 0)
    apply_depth_noise(obs, m, g, key, step);
  if (m.merge_probability > 0) apply_merge(obs, m, g, key, step);
  if (m.split_probability > 0) apply_split(obs, m, g, key, step);
  apply_erosion(obs, m, g);
}

}  // namespace laxray
