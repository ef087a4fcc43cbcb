// Incremental rendering (EnvConfig::incremental_render): after a push only the moved objects'
// pixels are re-traced, and everything a rollout reads must equal a full render's bit for bit:
// the frame (depth, segmentation, shade), the visible fraction and the observation, along whole
// rollouts of every policy on Table I's scenes, with and without sensor noise. And a full render
// that traces only the tiles an object can meet equals one that traces every tile.
#include <catch2/catch.hpp>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/policies/policy.hpp"

using namespace laxray;

namespace {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  // memcmp's pointers must not be null even for zero bytes: an empty vector's data() may be.
  if (a.size() != b.size()) return false;
  return a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

bool same_observation(const Observation& a, const Observation& b) {
  return same_bits(a.depth, b.depth) && a.labels == b.labels && a.target_mask == b.target_mask &&
         a.episode == b.episode && a.step == b.step;
}

BenchConfig table1_config() {
  BenchConfig cfg;
  apply_bench_config_json(cfg,
                          read_json_file(std::string(LAXRAY_SOURCE_DIR) + "/scenarios/table1.json"),
                          "scenarios/table1.json");
  finalize_bench_config(cfg);
  return cfg;
}

struct Lockstep {
  int steps = 0, differing_steps = 0;
  long traced_tiles = 0, full_tiles = 0;
};

// one rollout of `policy_name` deciding on the incremental env's observations, a full-render env
// stepped alongside with the same pushes; every step's images and outcome compared
void lockstep_rollout(const BenchConfig& cfg, const std::string& policy_name, const Scene& scene,
                      uint64_t key, const std::shared_ptr<const SilhouetteCache>& cache,
                      EnvConfig env_config, Lockstep& out) {
  env_config.max_actions = cfg.max_actions;
  env_config.reveal = cfg.reveal;
  EnvConfig full_config = env_config;
  env_config.incremental_render = true;
  full_config.incremental_render = false;
  Env inc(env_config), full(full_config);
  inc.reset(scene, key);
  full.reset(scene, key);
  OraclePerception perception(cfg.pose_grid, cfg.occupancy, cache);
  PolicyOptions po;
  po.candidates = cfg.policy.candidates;
  po.der = cfg.policy.der;
  po.unveil = cfg.policy.unveil;
  std::unique_ptr<Policy> policy = make_policy(policy_name, perception, po);
  while (!inc.done()) {
    const Observation obs = inc.observe();
    const Observation ref = full.observe();
    REQUIRE(same_observation(obs, ref));
    const Decision d = policy->decide(obs);
    if (!d.has_action) break;
    const EnvStep a = inc.step(d.action), b = full.step(d.action);
    ++out.steps;
    out.traced_tiles += inc.last_traced_tiles();
    out.full_tiles += full.last_traced_tiles();
    const Frame &fa = inc.frame(), &fb = full.frame();
    const bool same = same_bits(fa.depth, fb.depth) && fa.seg == fb.seg &&
                      same_bits(fa.shade, fb.shade) && a.visible_fraction == b.visible_fraction &&
                      a.object == b.object && a.actual_distance == b.actual_distance &&
                      a.done == b.done;
    if (!same) ++out.differing_steps;
    INFO(policy_name << " step " << out.steps);
    CHECK(same);
  }
  CHECK(inc.done() == full.done());
  CHECK(inc.visible_fraction() == full.visible_fraction());
}

}  // namespace

TEST_CASE("incremental rendering equals a full render along rollouts of every policy",
          "[render][incremental]") {
  const BenchConfig cfg = table1_config();
  std::vector<std::shared_ptr<const SilhouetteCache>> caches;
  Lockstep total;
  for (const std::string& policy : cfg.policies)
    for (int occ : cfg.occluders)
      for (int s = 0; s < 2; ++s) {
        // der3's rollouts are the slow ones: one scene per count
        if (policy == "der3" && s > 0) continue;
        const uint64_t seed = bench_scene_seed(cfg.seed + 7001, occ, s);  // scenes no run uses
        const Scene scene = generate_bench_scene(cfg, occ, seed);
        const size_t c = bench_silhouette_cache(caches, scene, cfg.pose_grid);
        EnvConfig ec;
        ec.shade = s == 1;  // the colour image's shade too, on every second scene
        INFO(policy << ", " << occ << " occluders, scene seed " << seed);
        lockstep_rollout(cfg, policy, scene, seed, caches[c], ec, total);
      }
  CHECK(total.differing_steps == 0);
  REQUIRE(total.steps > 100);
  // and it saves work: a push re-traces a small part of the image
  CHECK(total.traced_tiles * 4 < total.full_tiles);
}

TEST_CASE("incremental rendering equals a full render under sensor noise",
          "[render][incremental]") {
  BenchConfig cfg = table1_config();
  const std::string noise_path = std::string(LAXRAY_SOURCE_DIR) + "/scenarios/noise/medium.json";
  cfg.noise = noise_model_from_json(read_json_file(noise_path), noise_path);
  std::vector<std::shared_ptr<const SilhouetteCache>> caches;
  Lockstep total;
  for (const std::string policy : {"dar", "der1", "unveil"})
    for (int occ : {4, 8}) {
      const uint64_t seed = bench_scene_seed(9103, occ, 0);
      const Scene scene = generate_bench_scene(cfg, occ, seed);
      const size_t c = bench_silhouette_cache(caches, scene, cfg.pose_grid);
      EnvConfig ec;
      ec.noise = cfg.noise;  // with camera jitter: the true camera renders
      INFO(policy << ", " << occ << " occluders, scene seed " << seed);
      lockstep_rollout(cfg, policy, scene, seed, caches[c], ec, total);
    }
  CHECK(total.differing_steps == 0);
  CHECK(total.steps > 6);
}

TEST_CASE("render_regions re-traces each tile once and only the tiles asked for",
          "[render][incremental]") {
  const Scene scene = generate_scene(GeneratorConfig{}, 4242);
  Renderer r(scene.model);
  r.set_state(scene.state);
  Frame full;
  r.render(full);
  // a frame whose pixels are all wrong: only the traced tiles become the full render's
  Frame f = full;
  std::fill(f.depth.begin(), f.depth.end(), -1.0f);
  std::fill(f.seg.begin(), f.seg.end(), 255);
  // two overlapping rectangles, one sticking out of the image, one empty
  const int traced = r.render_regions(f, {PixelRect{10, 10, 30, 16}, PixelRect{26, 14, 41, 22},
                                          PixelRect{250, 250, 300, 300}, PixelRect{5, 5, 5, 9}});
  // tiles: columns 2..7 x rows 2..3 (the first), columns 6..10 x rows 3..5 (the second, 2 shared),
  // column 62..63 x row 62..63 (the third)
  CHECK(traced == 12 + 15 - 2 + 4);
  int retraced = 0;
  for (int v = 0; v < full.height; ++v)
    for (int u = 0; u < full.width; ++u) {
      const size_t p = static_cast<size_t>(v) * full.width + u;
      const bool in = (u >= 8 && u < 32 && v >= 8 && v < 16) ||
                      (u >= 24 && u < 44 && v >= 12 && v < 24) || (u >= 248 && v >= 248);
      if (in) {
        ++retraced;
        CHECK(f.depth[p] == full.depth[p]);
        CHECK(f.seg[p] == full.seg[p]);
      } else {
        CHECK(f.seg[p] == 255);
      }
    }
  CHECK(retraced == 16 * traced);
  Frame small;
  CHECK_THROWS_AS(r.render_regions(small, {PixelRect{0, 0, 4, 4}}), Error);
  CHECK_THROWS_AS(r.render_regions(f, {PixelRect{0, 0, 4, 4}}, true), Error);  // no shade image
}

TEST_CASE("render: skipping object-free tiles equals tracing every tile", "[render][incremental]") {
  GeneratorConfig g;
  int frames = 0;
  for (int occ : {0, 2, 6, 12}) {
    g.occluders = occ;
    // no occluder cannot hide the target, and 12 do not fit with a hidden one
    g.max_visible_fraction = occ == 0 || occ > 8 ? 1.0 : 0.0;
    for (int k = 0; k < 6; ++k) {
      Scene scene = generate_scene(g, 7100 + 31 * k + occ);
      Renderer marked(scene.model), every(scene.model);
      every.set_skip_object_free_tiles(false);
      uint64_t rng = 99 + k;
      for (int step = 0; step < 6; ++step) {
        marked.set_state(scene.state);
        every.set_state(scene.state);
        Frame a, b;
        marked.render(a, step % 2 == 1);
        every.render(b, step % 2 == 1);
        INFO(occ << " occluders, scene " << k << ", step " << step);
        CHECK(same_bits(a.depth, b.depth));
        CHECK(a.seg == b.seg);
        CHECK(same_bits(a.shade, b.shade));
        ++frames;
        if (scene.model.object_count() < 2) break;
        // a random occluder pushed a random distance (chains may carry the target)
        rng = rng * 6364136223846793005ull + 1442695040888963407ull;
        int obj = static_cast<int>((rng >> 33) % scene.model.object_count());
        if (obj == scene.model.target)
          obj = (obj + 1) % static_cast<int>(scene.model.object_count());
        push_lateral(scene.model, scene.state, obj,
                     (static_cast<double>((rng >> 11) % 2001) / 1000.0 - 1.0) * 0.2);
      }
    }
  }
  CHECK(frames > 100);
}
