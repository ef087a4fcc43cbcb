// The optimum (privileged/optimal.hpp): its visibility test equals the renderer's, it equals brute
// force on small scenes, its plan replays as a rollout, and no policy beats it on the CI
// protocol.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <functional>
#include <map>

#include "ci_protocol.hpp"
#include "hand_scenes.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/policies/unveil.hpp"
#include "laxray/privileged/optimal.hpp"

using namespace laxray;

namespace {

Scene bench_scene(int occluders, int k) {
  BenchConfig c;
  return generate_bench_scene(c, occluders, bench_scene_seed(0, occluders, k));
}

// every action the planner has at a state, computed the slow way: from a full render's
// observation
std::vector<OptimalPush> all_actions(const Scene& scene, const SceneState& s,
                                     const OptimalOptions& o) {
  Scene now = scene;
  now.state = s;
  return optimal_actions(scene.model, s, test::observe(now), o);
}

// the visible fraction from a full render
double full_visible(const Scene& scene, const SceneState& s) {
  Renderer r(scene.model);
  r.set_state(s);
  Frame f;
  r.render(f);
  return target_visible_fraction(scene.model, s, f);
}

// Brute force: does any sequence of exactly `pushes_left` more pushes (stopping early when
// revealed, as a rollout does) reveal the target? Every action, no memo, no bound.
bool reveals_within(const Scene& scene, const SceneState& s, int pushes_left, double reveal,
                    const OptimalOptions& o) {
  if (full_visible(scene, s) >= reveal) return true;
  if (pushes_left == 0) return false;
  for (const OptimalPush& p : all_actions(scene, s, o)) {
    SceneState child = s;
    push_lateral(scene.model, child, p.object, p.action.distance);
    if (reveals_within(scene, child, pushes_left - 1, reveal, o)) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("optimal: its partial re-traces equal a full render", "[optimal]") {
  // random push sequences on generated scenes: re-tracing the target's rectangle (the
  // visibility test) gives the full render's pixels there, re-tracing the object band into the
  // first state's frame (an expansion) gives its object pixels and candidates, and the full
  // render has no target pixel outside the rectangle and no object pixel outside the band
  for (int occluders : {2, 6, 8})
    for (int k = 0; k < 3; ++k) {
      Scene scene = bench_scene(occluders, k);
      const PixelRect band = object_pixel_band(scene.model, scene.state);
      PixelRect rect = target_pixel_rect(scene.model, scene.state);
      CHECK(band.v1 - band.v0 < scene.model.camera.height);  // it saves something
      Renderer r(scene.model);
      Frame full, region, banded;
      r.set_state(scene.state);
      r.render(region);
      r.render(banded);
      uint64_t rng = 12345 + 77 * k + occluders;
      for (int step = 0; step < 12; ++step) {
        // a random occluder pushed a random distance
        rng = rng * 6364136223846793005ull + 1442695040888963407ull;
        int obj = static_cast<int>((rng >> 33) % scene.model.object_count());
        if (obj == scene.model.target)
          obj = (obj + 1) % static_cast<int>(scene.model.object_count());
        const double d = (static_cast<double>((rng >> 11) % 2001) / 1000.0 - 1.0) * 0.25;
        push_lateral(scene.model, scene.state, obj, d);
        // a chain may carry the target (the paper's rule): the rectangle follows it, as the
        // optimum's view does
        rect = target_pixel_rect(scene.model, scene.state);
        r.set_state(scene.state);
        r.render(full);
        r.render_region(region, rect);
        r.render_region(banded, band);
        const int W = full.width;
        const uint8_t id = seg_id_of_object(scene.model.target);
        int outside = 0, differ = 0, band_differ = 0, objects_outside_band = 0;
        for (int v = 0; v < full.height; ++v)
          for (int u = 0; u < W; ++u) {
            const size_t p = static_cast<size_t>(v) * W + u;
            const bool in = u >= rect.u0 && u < rect.u1 && v >= rect.v0 && v < rect.v1;
            if (in) differ += full.seg[p] != region.seg[p] || full.depth[p] != region.depth[p];
            if (!in) outside += full.seg[p] == id;
            // object and target pixels (all that the candidates read, objects.cpp) are the
            // full render's; the shelf's depth outside the band may differ in its last bits
            // (its boards overlap at the edges: which one a ray hits depends on the BVH)
            if (full.seg[p] >= kSegObjectBase || banded.seg[p] >= kSegObjectBase)
              band_differ += full.seg[p] != banded.seg[p] || full.depth[p] != banded.depth[p];
            const bool in_band = v >= band.v0 && v < band.v1;
            if (!in_band) objects_outside_band += full.seg[p] >= kSegObjectBase;
          }
        // so an expansion's candidates are the full render's
        const Observation o_full = make_observation(scene.model, full);
        const Observation o_band = make_observation(scene.model, banded);
        for (bool clipped : {false, true}) {
          SceneEstimate e_full = estimate_objects(o_full), e_band = estimate_objects(o_band);
          if (clipped) {
            clip_depths(e_full);
            clip_depths(e_band);
          }
          const auto c_full = candidate_pushes(o_full, e_full);
          const auto c_band = candidate_pushes(o_band, e_band);
          REQUIRE(c_full.size() == c_band.size());
          for (size_t i = 0; i < c_full.size(); ++i) {
            CHECK(c_full[i].label == c_band[i].label);
            CHECK(c_full[i].distance == c_band[i].distance);
            CHECK(c_full[i].side == c_band[i].side);
          }
        }
        CHECK(differ == 0);
        CHECK(outside == 0);
        CHECK(band_differ == 0);
        CHECK(objects_outside_band == 0);
      }
    }
}

TEST_CASE("optimal: true-state pushes on a hand scene", "[optimal]") {
  // target cube at x = 0 far back; a spans x in [-0.10, 0], c spans [0.05, 0.12], both at
  // z = 0.20; shelf walls at x = -0.25 and 0.25
  test::Builder b;
  b.target(0.0, 0.45);
  const int a = b.box(-0.10, 0.00, 0.20);
  const int c = b.box(0.05, 0.12, 0.20);
  const double blade = b.scene.model.blade_thickness;
  OptimalOptions o;
  std::map<std::pair<int, int>, std::vector<double>> by_edge;  // (object, side) -> distances
  // to contact (the paper's), or one blade short of it (candidates.blade_margin, ours)
  for (bool margin : {false, true}) {
    o.candidates.blade_margin = margin;
    const double stop = margin ? blade : 0.0;
    by_edge.clear();
    for (const OptimalPush& p : true_state_pushes(b.scene.model, b.scene.state, o))
      by_edge[{p.object, p.action.side}].push_back(p.action.distance);
    auto check = [&](int object, int side, double contact) {
      const std::vector<double>& d = by_edge[{object, side}];
      REQUIRE(d.size() == 2);
      const double dir = side < 0 ? 1.0 : -1.0;
      CHECK(d[0] == Approx(dir * (contact - stop)).margin(1e-8));  // to contact (less a blade)
      CHECK(d[1] == Approx(dir * 0.5 * (contact - stop)).margin(1e-8));  // and half of it
    };
    check(a, -1, 0.05);  // a to the right: meets c after 5 cm
    check(a, +1, 0.15);  // a to the left: the wall after 15 cm
    check(c, -1, 0.13);  // c to the right: the wall
    check(c, +1, 0.05);  // c to the left: meets a
    CHECK(by_edge.size() == 4);
  }
  o.candidates.blade_margin = false;

  // an object in the blade's way from the opening blocks that edge: e at x in [-0.13, -0.105]
  // in front of a overlaps a's left slot [-0.11, -0.10] x [0, 0.20]
  const int e = b.box(-0.13, -0.105, 0.08, 0.04);
  by_edge.clear();
  o.half_steps = false;
  for (const OptimalPush& p : true_state_pushes(b.scene.model, b.scene.state, o))
    by_edge[{p.object, p.action.side}].push_back(p.action.distance);
  CHECK(by_edge.count({a, -1}) == 0);
  REQUIRE(by_edge.count({a, +1}) == 1);
  CHECK(by_edge[{a, +1}].size() == 1);  // no half step
  // e to the left: the wall after 12 cm; to the right: blocked by nothing up to the target's
  // column? e (z in [0.06, 0.10]) meets no object in its depth band: the wall after 35.5 cm
  CHECK(by_edge[{e, +1}][0] == Approx(-0.12).margin(1e-8));
  CHECK(by_edge[{e, -1}][0] == Approx(0.355).margin(1e-8));
}

TEST_CASE("optimal: equals brute force over every sequence of up to 3 pushes", "[optimal]") {
  OptimalOptions o;
  int multi_push = 0;
  for (const auto& [occluders, k] :
       std::vector<std::pair<int, int>>{{2, 0}, {2, 4}, {2, 7}, {3, 4}}) {
    const Scene scene = bench_scene(occluders, k);
    const OptimalResult r = plan_optimal(scene, 3, 0.9, o);
    int brute = -1;  // the fewest pushes that reveal, by brute force (-1: none within 3)
    for (int n = 0; n <= 3 && brute < 0; ++n)
      if (reveals_within(scene, scene.state, n, 0.9, o)) brute = n;
    INFO(occluders << " occluders, scene " << k);
    REQUIRE(r.status != OptimalStatus::kLimit);
    CHECK((r.status == OptimalStatus::kSolved ? static_cast<int>(r.plan.size()) : -1) == brute);
    if (brute >= 2) ++multi_push;
    // the plan, replayed on the true state, reveals the target after its last push only
    SceneState s = scene.state;
    for (size_t i = 0; i < r.plan.size(); ++i) {
      CHECK(full_visible(scene, s) < 0.9);
      push_lateral(scene.model, s, r.plan[i].object, r.plan[i].action.distance);
    }
    if (r.status == OptimalStatus::kSolved) {
      CHECK(full_visible(scene, s) >= 0.9);
      CHECK(full_visible(scene, s) == r.final_visible_fraction);
    }
  }
  CHECK(multi_push >= 2);  // the cases are not all one push
}

TEST_CASE("optimal: a rollout replays the plan, budget 0 and unsolvable scenes", "[optimal]") {
  const Scene scene = bench_scene(4, 2);
  RolloutConfig c;
  OptimalResult plan;
  const RolloutResult r = run_optimal_rollout(scene, c, OptimalOptions{}, &plan);
  REQUIRE(plan.status == OptimalStatus::kSolved);
  CHECK(r.success);
  CHECK(r.policy == "optimal");
  CHECK(r.steps.size() == plan.plan.size());
  CHECK(r.final_visible_fraction == plan.final_visible_fraction);
  // the same result twice (deterministic)
  CHECK(trace_hash(run_optimal_rollout(scene, c, OptimalOptions{})) == trace_hash(r));

  // one push fewer than needed: proven unsolvable within that budget
  c.max_actions = static_cast<int>(plan.plan.size()) - 1;
  OptimalResult fewer;
  const RolloutResult f = run_optimal_rollout(scene, c, OptimalOptions{}, &fewer);
  CHECK(fewer.status == OptimalStatus::kUnsolvable);
  CHECK(fewer.depth == c.max_actions);
  CHECK_FALSE(f.success);
  CHECK(f.termination == "unsolvable");
  CHECK(f.steps.empty());

  // a state limit too small, no beam: no plan known
  OptimalOptions tiny;
  tiny.max_states = 3;
  tiny.beam_width = 0;
  c.max_actions = 10;
  OptimalResult limited;
  const RolloutResult l = run_optimal_rollout(scene, c, tiny, &limited);
  CHECK(limited.status == OptimalStatus::kLimit);
  CHECK(l.termination == "limit");
  CHECK_FALSE(l.success);
  // the same with the beam: a plan that reveals, no shorter than the optimum, with only the
  // levels searched whole excluded
  tiny.beam_width = 50;
  OptimalResult beam;
  const RolloutResult b = run_optimal_rollout(scene, c, tiny, &beam);
  REQUIRE(beam.status == OptimalStatus::kBound);
  CHECK(b.success);
  CHECK(b.termination == "bound");
  CHECK(beam.plan.size() >= plan.plan.size());
  CHECK(beam.depth < static_cast<int>(plan.plan.size()));
  CHECK(b.steps.size() == beam.plan.size());
}

TEST_CASE("optimal: no policy beats it on the CI protocol", "[optimal][regression]") {
  // the policies' rollouts are the baseline's (the regression test checks they are current)
  // (the first scenes only in the sanitizer build, tests/ci_protocol.hpp)
  const Json baseline = test::ci_baseline();
  BenchConfig config = test::ci_protocol();
  config.policies = {"optimal"};
  finalize_bench_config(config);
  const BenchResult run = run_bench(config);
  std::map<std::pair<int, int>, const RolloutRecord*> optimum;
  for (const RolloutRecord& r : run.rollouts) {
    CHECK(r.termination != "limit");
    optimum[{r.occluders, r.scene}] = &r;
  }
  int compared = 0;
  for (const Json& j : baseline.at("rollouts")) {
    const RolloutRecord p = rollout_record_from_json(j, "baseline");
    if (p.scene >= config.scenes) continue;
    const RolloutRecord& o = *optimum.at({p.occluders, p.scene});
    INFO(p.policy << ", " << p.occluders << " occluders, scene " << p.scene);
    if (p.success) {
      CHECK(o.success);
      CHECK(o.steps <= p.steps);
    }
    ++compared;
  }
  CHECK(compared >= 7 * 20);
}

// Table I's scene 20 at 6 occluders (seed 0): the optimum's plan pushes an object the camera
// does not see; its replay may (EnvConfig::allow_unseen_labels), a policy's Env may not
TEST_CASE("optimal: its replay pushes hidden objects, a policy's step may not", "[optimal]") {
  BenchConfig cfg;
  const uint64_t seed = bench_scene_seed(cfg.seed, 6, 20);
  const Scene scene = generate_bench_scene(cfg, 6, seed);
  RolloutConfig rc;
  const RolloutResult r = run_optimal_rollout(scene, rc, optimal_options(cfg));
  CHECK(r.success);
  Env env;
  env.reset(scene, 0);
  const Observation obs = env.observe();
  bool unseen = false;
  for (const StepRecord& s : r.steps) {
    const uint8_t label = s.action.label;
    unseen = unseen || std::find(obs.labels.begin(), obs.labels.end(), label) == obs.labels.end();
  }
  REQUIRE(unseen);
  for (const StepRecord& s : r.steps)
    if (std::find(obs.labels.begin(), obs.labels.end(), s.action.label) == obs.labels.end())
      CHECK_THROWS_WITH(env.step(s.action), Catch::Contains("not shown in the last observation"));
}

TEST_CASE("optimal: every built-in policy's action is in its action set", "[optimal]") {
  // Along each built-in policy's rollouts on Table I scenes (the paper's rules, and our earlier
  // protocol's blade margin and failed-push memory), every push taken is one of the optimum's
  // actions at that state (same object, same distance): so no policy can beat it on a
  // noise-free protocol. The rollouts are replayed push by push on the true state. Belief with
  // its earlier `search = horizon` too (the default is exact; its first pushes include every seen
  // object's grid pushes).
  const std::string root = LAXRAY_SOURCE_DIR;
  int beyond = 0;  // belief's pushes beyond the candidates (its halves, its grid pushes)
  for (const int variant : {0, 1, 2}) {
    const bool earlier = variant == 1;
    BenchConfig config;
    apply_bench_config_json(config, read_json_file(root + "/scenarios/table1.json"),
                            "scenarios/table1.json");
    config.policy.candidates.blade_margin = earlier;
    config.policy.candidates.futile_memory = earlier;
    config.policies.clear();
    // the stacked policies also pick and place, outside the paper's push-only action set
    for (const std::string& name : policy_names())
      if (name != kOptimalName && name != "darss" && name != "mctsss" &&
          (variant < 2 || name == "belief"))
        config.policies.push_back(name);
    if (variant == 2) config.policy.belief.search = BeliefSearch::kHorizon;
    config.occluders = {2, 6, 8};
    config.scenes = earlier ? 2 : 4;
    finalize_bench_config(config);
    const OptimalOptions options = optimal_options(config);
    std::vector<std::shared_ptr<const SilhouetteCache>> caches;
    int pushes = 0;
    for (const BenchTask& t : bench_tasks(config)) {
      const std::string& name = config.policies[static_cast<size_t>(t.policy)];
      const int occ = config.occluders[static_cast<size_t>(t.occluders_index)];
      Scene scene = generate_bench_scene(config, occ, t.scene_seed);
      const size_t c = bench_silhouette_cache(caches, scene, config.pose_grid);
      const RolloutResult r =
          run_bench_rollout(config, name, scene, t.scene_seed, caches[c], nullptr, false);
      for (size_t k = 0; k < r.steps.size(); ++k) {
        const StepRecord& step = r.steps[k];
        INFO(name << ", " << occ << " occluders, scene " << t.scene << ", step " << k
                  << (earlier ? " (earlier protocol)" : "")
                  << (variant == 2 ? " (belief.search = horizon)" : ""));
        REQUIRE(step.object >= 0);
        const std::vector<OptimalPush> actions =
            optimal_actions(scene.model, scene.state, test::observe(scene), options);
        const auto in = std::find_if(actions.begin(), actions.end(), [&](const OptimalPush& p) {
          return p.object == step.object && p.action.distance == step.action.distance;
        });
        CHECK(in != actions.end());
        if (in != actions.end()) beyond += in->source == "grid" || in->source == "half-candidate";
        ++pushes;
        push_lateral(scene.model, scene.state, step.object, step.action.distance);
        CHECK(full_visible(scene, scene.state) == Approx(step.visible_fraction).margin(1e-12));
      }
    }
    CHECK(pushes > (variant == 2 ? 10 : 100));
  }
  CHECK(beyond > 0);
}
