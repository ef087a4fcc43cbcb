// The oracle's best-explaining poses (perception/pose_fit.hpp): the capped, running-minimum and
// incremental violation counts against the uncapped reference, on noisy observations where no
// pose is exactly consistent.
#include <algorithm>
#include <catch2/catch.hpp>

#include "laxray/bench/bench.hpp"
#include "laxray/engine/noise.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/perception/pose_fit.hpp"
#include "tests/hand_scenes.hpp"

using namespace laxray;
using laxray::test::observe;
using laxray::test::shared_cache;

namespace {

std::vector<int> capped_at(const std::vector<int>& counts, int cap) {
  std::vector<int> out = counts;
  for (int& c : out) c = std::min(c, cap + 1);
  return out;
}

// Table I's scene `index` with `occluders` occluders, its first observation under medium noise
Observation noisy_observation(int occluders, int index, Scene* scene_out = nullptr) {
  BenchConfig cfg;
  const uint64_t seed = bench_scene_seed(cfg.seed, occluders, index);
  const Scene scene = generate_bench_scene(cfg, occluders, seed);
  Observation obs = observe(scene);
  NoiseModel noise;
  noise.depth_sigma_base = 0.003;
  noise.dropout_probability = 0.02;
  noise.erode_pixels = 1;
  apply_observation_noise(obs, noise, seed, 0);
  if (scene_out) *scene_out = scene;
  return obs;
}

}  // namespace

TEST_CASE("pose_fit: capped and running-minimum counts equal the reference", "[pose_fit]") {
  const SilhouetteCache& cache = *shared_cache();
  for (int k = 0; k < 3; ++k) {
    INFO("scene " << k);
    const Observation obs = noisy_observation(6, k);
    const std::vector<int> all = pose_violations(obs, cache);
    REQUIRE(all.size() == static_cast<size_t>(cache.grid().size()));
    for (int cap : {0, 3, 40})
      CHECK(pose_violations_capped(obs, cache, {}, cap) == capped_at(all, cap));
    const int best = *std::min_element(all.begin(), all.end());
    CHECK(pose_violations_to_minimum(obs, cache, {}) == capped_at(all, best));
  }
}

TEST_CASE("pose_fit: the incremental update equals a recount", "[pose_fit]") {
  const SilhouetteCache& cache = *shared_cache();
  Scene scene;
  const Observation parent = noisy_observation(6, 1, &scene);
  const int cap = 12;
  const std::vector<int> parent_counts = pose_violations_capped(parent, cache, {}, cap);
  // a push of one occluder: the change is where the clean images before and after differ
  const Observation before = observe(scene);
  push_lateral(scene.model, scene.state, 1, 0.04);
  const Observation moved = observe(scene);
  const int W = moved.width(), H = moved.height();
  PixelRect changed{W, H, 0, 0};
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      if (moved.depth[p] != before.depth[p] || moved.labels[p] != before.labels[p] ||
          moved.target_mask[p] != before.target_mask[p]) {
        changed.u0 = std::min(changed.u0, u);
        changed.v0 = std::min(changed.v0, v);
        changed.u1 = std::max(changed.u1, u + 1);
        changed.v1 = std::max(changed.v1, v + 1);
      }
    }
  REQUIRE_FALSE(changed.empty());
  REQUIRE(changed.u1 - changed.u0 < W);  // a local change, not the whole image
  // the noisy parent with the changed rectangle replaced (the update's contract: equal outside)
  Observation after = parent;
  for (int v = changed.v0; v < changed.v1; ++v)
    for (int u = changed.u0; u < changed.u1; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      after.depth[p] = moved.depth[p];
      after.labels[p] = moved.labels[p];
      after.target_mask[p] = moved.target_mask[p];
    }
  CHECK(pose_violations_capped_update(after, cache, {}, cap, parent, parent_counts, changed) ==
        pose_violations_capped(after, cache, {}, cap));
}
