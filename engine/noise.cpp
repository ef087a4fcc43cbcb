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

void apply_observation_noise(Observation& obs, const NoiseModel& m, uint64_t key, int step) {
  const int W = obs.width(), H = obs.height();
  const size_t n = obs.pixels();
  const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
  auto neighbour = [&](size_t p, int k, size_t& q) {
    const int u = static_cast<int>(p % W) + du[k], v = static_cast<int>(p / W) + dv[k];
    if (u < 0 || v < 0 || u >= W || v >= H) return false;
    q = static_cast<size_t>(v) * W + u;
    return true;
  };
  // dropout: near depth edges of the true depth, and anywhere
  if (m.dropout_edge_probability > 0 || m.dropout_probability > 0) {
    std::vector<int> dist(n, 1 << 20);  // city-block distance to an edge pixel
    std::vector<size_t> frontier;
    for (size_t p = 0; p < n; ++p)
      for (int k = 0; k < 4; ++k) {
        size_t q;
        if (neighbour(p, k, q) &&
            std::abs(obs.depth[p] - obs.depth[q]) > m.dropout_edge_threshold) {
          dist[p] = 0;
          frontier.push_back(p);
          break;
        }
      }
    for (int r = 1; r <= m.dropout_edge_radius; ++r) {
      std::vector<size_t> next;
      for (size_t p : frontier)
        for (int k = 0; k < 4; ++k) {
          size_t q;
          if (neighbour(p, k, q) && dist[q] > r) {
            dist[q] = r;
            next.push_back(q);
          }
        }
      frontier.swap(next);
    }
    Rng rng(noise_stream(m, key, step, kDropout));
    for (size_t p = 0; p < n; ++p) {
      const double prob =
          dist[p] <= m.dropout_edge_radius ? m.dropout_edge_probability : m.dropout_probability;
      if (rng.uniform() < prob) obs.depth[p] = 0;
    }
  }
  // depth noise growing with depth^2
  if (m.depth_sigma_base > 0 || m.depth_sigma_quadratic > 0) {
    Rng rng(noise_stream(m, key, step, kDepth));
    for (size_t p = 0; p < n; ++p) {
      const double z = obs.depth[p];
      if (!(z > 0)) continue;
      const double sigma = m.depth_sigma_base + m.depth_sigma_quadratic * z * z;
      obs.depth[p] = static_cast<float>(std::max(1e-3, z + sigma * gaussian(rng)));
    }
  }
  // merge touching neighbours (union-find over labels, pairs in ascending order)
  if (m.merge_probability > 0) {
    std::set<std::pair<int, int>> pairs;
    for (size_t p = 0; p < n; ++p) {
      if (obs.labels[p] == kNoObject) continue;
      for (int k = 0; k < 4; k += 2) {  // right and down neighbours cover every pair
        size_t q;
        if (neighbour(p, k, q) && obs.labels[q] != kNoObject && obs.labels[q] != obs.labels[p])
          pairs.insert(
              {std::min(obs.labels[p], obs.labels[q]), std::max(obs.labels[p], obs.labels[q])});
      }
    }
    std::vector<int> root(256);
    std::iota(root.begin(), root.end(), 0);
    auto find = [&](int a) {
      while (root[static_cast<size_t>(a)] != a) a = root[static_cast<size_t>(a)];
      return a;
    };
    Rng rng(noise_stream(m, key, step, kMerge));
    for (const auto& [a, b] : pairs)
      if (rng.uniform() < m.merge_probability) {
        const int ra = find(a), rb = find(b);
        root[static_cast<size_t>(std::max(ra, rb))] = std::min(ra, rb);
      }
    for (uint8_t& l : obs.labels)
      if (l != kNoObject) l = static_cast<uint8_t>(find(l));
  }
  // split masks at a column of their middle half
  if (m.split_probability > 0) {
    std::vector<int> u_min(256, W), u_max(256, -1);
    for (size_t p = 0; p < n; ++p) {
      const uint8_t l = obs.labels[p];
      if (l == kNoObject) continue;
      u_min[l] = std::min(u_min[l], static_cast<int>(p % W));
      u_max[l] = std::max(u_max[l], static_cast<int>(p % W));
    }
    std::vector<int> new_label(256, 0);
    int free_label = 255;
    Rng rng(noise_stream(m, key, step, kSplit));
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
    for (size_t p = 0; p < n; ++p) {
      const uint8_t l = obs.labels[p];
      if (l != kNoObject && new_label[l] && static_cast<int>(p % W) > u_min[l])
        obs.labels[p] = static_cast<uint8_t>(new_label[l]);
    }
  }
  // erosion of every mask
  for (int it = 0; it < m.erode_pixels; ++it) {
    const std::vector<uint8_t> labels = obs.labels, target = obs.target_mask;
    for (size_t p = 0; p < n; ++p)
      for (int k = 0; k < 4; ++k) {
        size_t q;
        if (!neighbour(p, k, q)) continue;
        if (labels[p] != kNoObject && labels[q] != labels[p]) obs.labels[p] = kNoObject;
        if (target[p] && !target[q]) obs.target_mask[p] = 0;
      }
  }
}

}  // namespace laxray
