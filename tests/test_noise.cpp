// The sensor-noise model (engine/noise.hpp): each component does what it says, draws are
// seeded and deterministic, and no noise is exactly today's simulator.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <set>

#include "laxray/bench/bench.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/noise.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/policies/policy.hpp"
#include "tests/hand_scenes.hpp"

using namespace laxray;

namespace {

Scene generated(int occluders, uint64_t seed) {
  GeneratorConfig g;
  g.occluders = occluders;
  return generate_scene(g, seed);
}

using test::observe;

using test::oracle_rollout;

std::set<uint8_t> label_set(const Observation& o) {
  std::set<uint8_t> s(o.labels.begin(), o.labels.end());
  s.erase(kNoObject);
  return s;
}

}  // namespace

TEST_CASE("noise: an all-zero model is no noise, byte for byte", "[noise]") {
  const NoiseModel zero;
  CHECK_FALSE(zero.enabled());
  const Scene scene = generated(6, 5);
  for (const char* p : {"dar", "scan"})
    CHECK(trace_hash(oracle_rollout(scene, p, &zero, 9)) ==
          trace_hash(oracle_rollout(scene, p, nullptr, 0)));
  BenchConfig c;
  CHECK_FALSE(bench_config_to_json(c).contains("noise"));
}

TEST_CASE("noise: depth sigma grows with depth squared", "[noise]") {
  NoiseModel m;
  m.depth_sigma_quadratic = 0.004;
  Observation obs;
  obs.camera.width = obs.camera.height = 200;
  for (double z : {0.5, 1.0}) {
    obs.depth.assign(obs.pixels(), static_cast<float>(z));
    obs.labels.assign(obs.pixels(), 0);
    obs.target_mask.assign(obs.pixels(), 0);
    Observation noisy = obs;
    apply_observation_noise(noisy, m, 1, 0);
    double s = 0, s2 = 0;
    for (float d : noisy.depth) {
      s += d - z;
      s2 += (d - z) * (d - z);
    }
    const double n = static_cast<double>(obs.pixels());
    const double sigma = std::sqrt(s2 / n - (s / n) * (s / n));
    CHECK(sigma == Approx(0.004 * z * z).epsilon(0.03));
    CHECK(std::abs(s / n) < 4 * sigma / std::sqrt(n));
  }
}

TEST_CASE("noise: deterministic per (seed, rollout key, step)", "[noise]") {
  NoiseModel m;
  m.depth_sigma_base = 0.002;
  m.dropout_edge_probability = 0.3;
  m.merge_probability = 0.3;
  m.split_probability = 0.3;
  const Observation clean = observe(generated(6, 1));
  auto noisy = [&](const NoiseModel& model, uint64_t key, int step) {
    Observation o = clean;
    apply_observation_noise(o, model, key, step);
    return o;
  };
  const Observation a = noisy(m, 3, 1);
  CHECK(a.depth == noisy(m, 3, 1).depth);
  CHECK(a.labels == noisy(m, 3, 1).labels);
  CHECK(a.depth != noisy(m, 3, 2).depth);
  CHECK(a.depth != noisy(m, 4, 1).depth);
  NoiseModel other = m;
  other.seed = 1;
  CHECK(a.depth != noisy(other, 3, 1).depth);
}

TEST_CASE("noise: dropout stays near depth edges", "[noise]") {
  NoiseModel m;
  m.dropout_edge_probability = 1;
  m.dropout_edge_radius = 1;
  const Observation clean = observe(generated(4, 2));
  Observation o = clean;
  apply_observation_noise(o, m, 1, 0);
  const int W = clean.width(), H = clean.height();
  int dropped = 0;
  for (int v = 1; v + 1 < H; ++v)
    for (int u = 1; u + 1 < W; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      if (o.depth[p] != 0 || clean.depth[p] == 0) continue;
      ++dropped;
      // within one pixel of a step over the threshold in the true depth
      bool near = false;
      for (int dv = -2; dv <= 2; ++dv)
        for (int du = -2; du <= 2; ++du) {
          const size_t q = static_cast<size_t>(v + dv) * W + u + du;
          if (v + dv < 0 || v + dv >= H || u + du < 0 || u + du >= W) continue;
          for (size_t r : {q + 1, q + W})
            if (r < clean.pixels() && std::abs(clean.depth[q] - clean.depth[r]) > 0.02) near = true;
        }
      CHECK(near);
    }
  CHECK(dropped > 200);
}

TEST_CASE("noise: merge, split and erosion change the masks", "[noise]") {
  const Observation clean = observe(generated(8, 4));
  const std::set<uint8_t> before = label_set(clean);
  REQUIRE(before.size() >= 3);
  {
    NoiseModel m;
    m.split_probability = 1;
    Observation o = clean;
    apply_observation_noise(o, m, 1, 0);
    CHECK(label_set(o).size() > before.size());
  }
  {
    NoiseModel m;
    m.merge_probability = 1;
    Observation o = clean;
    apply_observation_noise(o, m, 1, 0);
    CHECK(label_set(o).size() < before.size());
    // a merged mask keeps every pixel
    for (size_t p = 0; p < o.pixels(); ++p) CHECK((o.labels[p] != 0) == (clean.labels[p] != 0));
  }
  {
    NoiseModel m;
    m.erode_pixels = 2;
    Observation o = clean;
    apply_observation_noise(o, m, 1, 0);
    long a = 0, b = 0, ta = 0, tb = 0;
    for (size_t p = 0; p < o.pixels(); ++p) {
      a += clean.labels[p] != 0;
      b += o.labels[p] != 0;
      ta += clean.target_mask[p];
      tb += o.target_mask[p];
      if (o.labels[p]) CHECK(o.labels[p] == clean.labels[p]);
    }
    CHECK(b < a);
    CHECK(tb <= ta);
  }
}

TEST_CASE("noise: camera jitter is a seeded calibration error", "[noise]") {
  NoiseModel m;
  m.camera_position_sigma = 0.01;
  m.camera_angle_sigma_deg = 1;
  const Camera c;
  const Camera a = jitter_camera(c, m, 7), b = jitter_camera(c, m, 7), d = jitter_camera(c, m, 8);
  CHECK(a == b);
  CHECK_FALSE(a == c);
  CHECK_FALSE(a == d);
  CHECK(std::abs(a.position[0] - c.position[0]) < 0.06);
  CHECK(a.width == c.width);
  // a rollout under jitter still runs and is reproducible
  const Scene scene = generated(4, 8);
  CHECK(trace_hash(oracle_rollout(scene, "dar", &m, 3)) ==
        trace_hash(oracle_rollout(scene, "dar", &m, 3)));
}

TEST_CASE("noise: bench runs are the same for any thread count and keep the model", "[noise]") {
  BenchConfig c;
  c.policies = {"dar", "der1"};
  c.occluders = {4};
  c.scenes = 4;
  Json j = {{"noise",
             {{"depth_sigma_base", 0.001},
              {"depth_sigma_quadratic", 0.002},
              {"dropout_edge_probability", 0.2},
              {"merge_probability", 0.1},
              {"erode_pixels", 1},
              {"camera_position_sigma", 0.003}}}};
  apply_bench_config_json(c, j, "cfg");
  REQUIRE(c.noise.enabled());
  BenchRunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const BenchResult a = run_bench(c, one), b = run_bench(c, two);
  REQUIRE(a.rollouts.size() == 8);
  for (size_t i = 0; i < a.rollouts.size(); ++i)
    CHECK(a.rollouts[i].trace_hash == b.rollouts[i].trace_hash);
  const Json back = bench_config_to_json(c);
  CHECK(back["noise"]["erode_pixels"] == 1);
  BenchConfig again;
  apply_bench_config_json(again, back, "back");
  CHECK(noise_model_to_json(again.noise) == noise_model_to_json(c.noise));
  // bad values name the field
  CHECK_THROWS_WITH(noise_model_from_json(Json{{"merge_probability", 2}}, "n.json"),
                    Catch::Contains("n.json.merge_probability"));
  CHECK_THROWS_WITH(noise_model_from_json(Json{{"sigma", 1}}, "n.json"),
                    Catch::Contains("unknown noise key \"sigma\""));
}
