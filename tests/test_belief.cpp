// The belief-space planner (policies/belief.hpp): its samples against the engine's renders, its
// visibility against the renderer's, its decisions from observations alone, its options.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstring>
#include <map>

#include "laxray/base/push_chain.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/policies/belief.hpp"
#include "laxray/policies/unveil.hpp"
#include "laxray/privileged/true_belief.hpp"
#include "tests/hand_scenes.hpp"

using namespace laxray;
using namespace laxray::test;

namespace {

// a sample as a scene the engine can render: its objects as polygons, the target as the target
Scene scene_of_sample(const Observation& obs, const BeliefSample& s) {
  Scene scene;
  scene.model.shelf = obs.shelf;
  scene.model.camera = obs.camera;
  scene.model.blade_thickness = obs.blade_thickness;
  for (size_t i = 0; i < s.object_count(); ++i) {
    const bool target = static_cast<int>(i) == s.target;
    const PolygonView p = s.polygon(i);
    const std::vector<Vec2> fp(p.v, p.v + p.n);
    scene.model.add_object(target ? ObjectKind::kTarget : ObjectKind::kPolygon, fp, s.height[i],
                           {90, 90, 90});
    scene.state.x.push_back(0);
    scene.state.z.push_back(0);
    scene.state.yaw.push_back(0);
  }
  return scene;
}

Frame render(const Scene& scene) {
  Renderer r(scene.model);
  r.set_state(scene.state);
  Frame f;
  r.render(f);
  return f;
}

// the target's visible fraction in a full render
double rendered_visible(const Scene& scene) {
  return target_visible_fraction(scene.model, scene.state, render(scene));
}

// a Table I scene (the paper's rules, seed 0) with `occluders` occluders
Scene table1_scene(int occluders, int index) {
  BenchConfig cfg;
  return generate_bench_scene(cfg, occluders, bench_scene_seed(cfg.seed, occluders, index));
}

// the share of the observation's object pixels that a sample renders as one of its (non-target)
// objects at nearly the observed depth
double rendered_object_match(const Observation& obs, const BeliefSample& s) {
  const Frame f = render(scene_of_sample(obs, s));
  size_t object_pixels = 0, matched = 0;
  for (size_t p = 0; p < obs.pixels(); ++p) {
    if (obs.labels[p] == kNoObject) continue;
    ++object_pixels;
    const int i = object_of_label(f.seg[p]);
    matched += i >= 0 && i != s.target && std::abs(f.depth[p] - obs.depth[p]) < 0.01f;
  }
  return object_pixels ? static_cast<double>(matched) / object_pixels : 1.0;
}

std::vector<double> uniform_weights(const Occupancy& occ) {
  std::vector<double> w(occ.consistent.size());
  for (size_t i = 0; i < w.size(); ++i) w[i] = occ.consistent[i] ? 1.0 : 0.0;
  return w;
}

}  // namespace

TEST_CASE("belief: hidden occluders are unseen and targets sit at consistent poses", "[belief]") {
  BeliefOptions o;
  o.samples = 12;
  o.hidden_max = 3;
  int hidden = 0;
  for (int k : {0, 1, 2}) {
    const Scene scene = table1_scene(6, k);
    const Observation obs = observe(scene);
    OraclePerception oracle(PoseGrid{}, OccupancyOptions{}, shared_cache());
    const Occupancy occ = oracle.predict(obs);
    SceneEstimate est = estimate_objects(obs);
    clip_depths(est);
    const std::vector<BeliefSample> samples =
        sample_shelves(obs, est, *shared_cache(), uniform_weights(occ), o);
    REQUIRE(samples.size() >= 10);
    for (const BeliefSample& s : samples) {
      INFO("scene " << k << ", pose " << s.pose);
      CHECK(occ.consistent[static_cast<size_t>(s.pose)] == 1);
      // no two objects of a sample overlap, and every one is inside the shelf
      const Box2 inside = shelf_interior(obs.shelf);
      for (size_t i = 0; i < s.object_count(); ++i) {
        const Box2 b = polygon_bounds(s.polygon(i));
        CHECK(b.min_x >= inside.min_x - 1e-9);
        CHECK(b.max_x <= inside.max_x + 1e-9);
        for (size_t j = i + 1; j < s.object_count(); ++j)
          CHECK_FALSE(polygons_overlap(s.polygon(i), s.polygon(j)));
      }
      // where a hidden occluder is the nearest surface of the sample's render, it lies behind
      // the observed depth less the oracle's tolerance: the observation cannot tell it is there
      const Frame f = render(scene_of_sample(obs, s));
      hidden += s.hidden;
      size_t seen_hidden = 0;
      for (size_t p = 0; p < f.depth.size(); ++p) {
        const int i = object_of_label(f.seg[p]);
        if (i < 0 || i >= static_cast<int>(s.object_count()) || s.label[static_cast<size_t>(i)] ||
            i == s.target)
          continue;
        seen_hidden += f.depth[p] < obs.depth[p] - 0.005f - 1e-5f;
      }
      CHECK(seen_hidden == 0);
      // the target at its pose is (nearly) hidden as in the observation: the seen objects are
      // fitted shapes, so a sliver of it may show between them
      CHECK(sample_visible_fraction(obs, s, 1) < 0.25);
    }
  }
  CHECK(hidden > 0);  // the test saw hidden occluders placed
}

TEST_CASE("belief: a sample's seen objects render where the observation sees them", "[belief]") {
  const Scene scene = table1_scene(4, 3);
  const Observation obs = observe(scene);
  OraclePerception oracle(PoseGrid{}, OccupancyOptions{}, shared_cache());
  SceneEstimate est = estimate_objects(obs);
  clip_depths(est);
  BeliefOptions o;
  o.samples = 4;
  const std::vector<BeliefSample> samples =
      sample_shelves(obs, est, *shared_cache(), uniform_weights(oracle.predict(obs)), o);
  REQUIRE(!samples.empty());
  // an observed object pixel is an object pixel of the sample, at nearly the observed depth
  for (const BeliefSample& s : samples) CHECK(rendered_object_match(obs, s) >= 0.9);
}

TEST_CASE("belief: the sampled visibility agrees with the renderer's", "[belief]") {
  // a hand scene: a box half in front of the target, pushed step by step to the right
  Builder b;
  b.target(0.0, 0.35);
  const int box = b.box(-0.06, 0.04, 0.12);
  Observation obs = observe(b.scene);
  BeliefSample s;
  for (size_t i = 0; i < b.scene.model.object_count(); ++i) {
    const std::vector<Vec2> w = world_footprint(b.scene.model, b.scene.state, i);
    s.offset.push_back(static_cast<uint32_t>(s.world.size()));
    s.count.push_back(static_cast<uint32_t>(w.size()));
    s.world.insert(s.world.end(), w.begin(), w.end());
    s.height.push_back(b.scene.model.height[i]);
    s.label.push_back(i == 0 ? kNoObject : seg_id_of_object(static_cast<int>(i)));
  }
  s.target = 0;
  for (int k = 0; k < 8; ++k) {
    const double rendered = rendered_visible(b.scene);
    INFO("step " << k << ": rendered " << rendered);
    CHECK(std::abs(sample_visible_fraction(obs, s, 1) - rendered) < 0.01);
    CHECK(std::abs(sample_visible_fraction(obs, s, 2) - rendered) < 0.08);
    // the same push in the engine and in the sample (the engine's push is push_chain)
    push_lateral(b.scene.model, b.scene.state, box, 0.015);
    std::vector<double> x(s.object_count()), z(s.object_count());
    const ChainPolygons polys{&s.world, s.offset.data(), s.count.data(),
                              static_cast<int>(s.object_count())};
    push_chain(polys, shelf_interior(obs.shelf), s.target, false, box, {1, 0}, 0.015, x.data(),
               z.data());
  }
}

TEST_CASE("belief: one push that reveals is found", "[belief]") {
  // the target behind one box with room to its right: one push reveals the target
  Builder b;
  b.target(-0.10, 0.30);
  b.box(-0.15, -0.05, 0.10);
  const Observation obs = observe(b.scene);
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  const std::unique_ptr<Policy> p = make_policy("belief", perception);
  const Decision d = p->decide(obs);
  REQUIRE(d.has_action);
  // one push in the samples where the target is where it is; a few samples put it elsewhere
  CHECK(d.score >= 1.0);
  CHECK(d.score < 1.5);
  Scene after = b.scene;
  push_lateral(after.model, after.state, object_of_label(d.action.label), d.action.distance);
  CHECK(rendered_visible(after) >= 0.9);
}

// The policy sees only observations: its decisions replayed from the recorded observations,
// with the scene overwritten by garbage, are the same pushes.
TEST_CASE("belief: decisions from observations alone, the hidden state garbage", "[belief]") {
  for (int k : {0, 5}) {
    Scene scene = table1_scene(8, k);
    std::vector<Observation> seen;
    std::vector<Decision> decided;
    {
      Env env;
      env.reset(scene, 0);
      OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
      const std::unique_ptr<Policy> p = make_policy("belief", perception);
      for (int t = 0; t < 4 && !env.done(); ++t) {
        seen.push_back(env.observe());
        decided.push_back(p->decide(seen.back()));
        if (!decided.back().has_action) break;
        env.step(decided.back().action);
      }
    }
    REQUIRE(!decided.empty());
    std::memset(scene.state.x.data(), 0xFF, scene.state.x.size() * sizeof(double));
    std::memset(scene.state.z.data(), 0xFF, scene.state.z.size() * sizeof(double));
    OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
    const std::unique_ptr<Policy> p = make_policy("belief", perception);
    for (size_t t = 0; t < seen.size(); ++t) {
      const Decision d = p->decide(seen[t]);
      REQUIRE(d.has_action == decided[t].has_action);
      CHECK(d.action.label == decided[t].action.label);
      CHECK(d.action.side == decided[t].action.side);
      CHECK(d.action.distance == decided[t].action.distance);
      CHECK(d.score == decided[t].score);
    }
  }
}

TEST_CASE("belief: a name make_policy, the registry and bench options know", "[belief]") {
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  CHECK(make_policy("belief", perception)->name() == "belief");
  CHECK_THROWS_WITH(register_policy("belief", nullptr), Catch::Contains("built-in"));
  BenchConfig c;
  c.policies = {"belief"};
  apply_bench_config_json(c, Json::parse(R"({"belief": {"samples": 4, "horizon": 3, "seed": 9}})"),
                          "s");
  CHECK(c.policy.belief.samples == 4);
  CHECK(bench_config_to_json(c)["belief"]["horizon"] == 3);
  CHECK(bench_config_to_json(c)["belief"]["seed"] == 9);
  c.reveal = 0.8;
  c.generator.objects.cuboid_side_max = 0.08;
  CHECK(belief_options(c).prior.cuboid_side_max == 0.08);
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"belief": {"nope": 1}})"), "s"),
                    Catch::Contains("nope"));
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"belief": {"samples": 0}})"), "s"),
                    Catch::Contains("s.belief.samples"));
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"belief": {"seed": -1}})"), "s"),
                    Catch::Contains("s.belief.seed"));
  PolicyOptions po;
  po.belief.horizon = 0;
  CHECK_THROWS_WITH(make_policy("belief", perception, po), Catch::Contains("belief.horizon"));
}

TEST_CASE("belief: results do not depend on the thread count", "[belief]") {
  BenchConfig c;
  c.policies = {"belief"};
  c.occluders = {2, 8};
  c.scenes = 3;
  c.seed = 11;
  BenchRunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const BenchResult a = run_bench(c, one), b = run_bench(c, two);
  REQUIRE(a.rollouts.size() == 6);
  CHECK(bench_result_json(a.config, a.rollouts, Json(), true).dump() ==
        bench_result_json(b.config, b.rollouts, Json(), true).dump());
}

// The privileged ablation: planned on the true layout (one sample), through the bench's options
TEST_CASE("belief: the belief.source = simulator ablation plans on the true layout", "[belief]") {
  BenchConfig c;
  c.policies = {"belief"};
  apply_bench_config_json(c, Json::parse(R"({"belief": {"source": "simulator"}})"), "s");
  CHECK(c.belief_source == "simulator");
  CHECK(bench_config_to_json(c)["belief"]["source"] == "simulator");
  BenchConfig bad = c;
  bad.belief_source = "oracle";
  CHECK_THROWS_WITH(finalize_bench_config(bad), Catch::Contains("belief.source"));
  // the true layout as a sample: every object where it is, the target visible as rendered
  const Scene scene = table1_scene(6, 4);
  TrueBelief truth(scene.model);
  truth.set_state(scene.state);
  const Observation obs = observe(scene);
  const std::vector<BeliefSample> s = truth.samples(obs);
  REQUIRE(s.size() == 1);
  REQUIRE(s[0].object_count() == scene.model.object_count());
  CHECK(s[0].target == scene.model.target);
  CHECK(sample_visible_fraction(obs, s[0], 1) == Approx(rendered_visible(scene)).margin(0.01));
  // only shown labels are named
  for (size_t i = 0; i < s[0].object_count(); ++i)
    if (s[0].label[i] != kNoObject)
      CHECK(std::find(obs.labels.begin(), obs.labels.end(), s[0].label[i]) != obs.labels.end());
  // a bench rollout with it runs and is deterministic
  c.occluders = {6};
  c.scenes = 2;
  finalize_bench_config(c);
  BenchRunOptions one;
  one.threads = 1;
  const BenchResult a = run_bench(c, one), b = run_bench(c, one);
  CHECK(bench_result_json(a.config, a.rollouts, Json(), true).dump() ==
        bench_result_json(b.config, b.rollouts, Json(), true).dump());
}

TEST_CASE("belief: plans for the observation's own success threshold", "[belief]") {
  // the same images told a lower goal (Observation::reveal): the push that reveals 30 % first can
  // differ from the one that reveals 90 % first, and it does on some of these scenes; the
  // environment hands its threshold over in every observation
  BenchConfig c;
  apply_bench_config_json(c,
                          read_json_file(std::string(LAXRAY_SOURCE_DIR) + "/scenarios/table1.json"),
                          "scenarios/table1.json");
  c.policies = {"belief"};
  finalize_bench_config(c);
  OraclePerception perception(c.pose_grid, c.occupancy, shared_cache());
  int differ = 0, decided = 0;
  for (int k = 0; k < 12; ++k) {
    EnvConfig e;
    e.reveal = 0.3;
    Env env(e);
    env.reset(bench_scene_seed(77, 6, k), 6, c.generator);
    Observation low = env.observe();
    CHECK(low.reveal == 0.3);
    Observation high = low;
    high.reveal = 0.9;
    const std::unique_ptr<Policy> a = make_policy("belief", perception, bench_policy_options(c));
    const std::unique_ptr<Policy> b = make_policy("belief", perception, bench_policy_options(c));
    const Decision dl = a->decide(low), dh = b->decide(high);
    if (!dl.has_action || !dh.has_action) continue;
    ++decided;
    differ += dl.action.label != dh.action.label || dl.action.distance != dh.action.distance;
  }
  CHECK(decided >= 10);
  CHECK(differ > 0);
  // a goal outside (0, 1] is refused, naming the field
  EnvConfig e;
  Env env(e);
  env.reset(3, 4, c.generator);
  Observation bad = env.observe();
  bad.reveal = 0;
  const std::unique_ptr<Policy> p = make_policy("belief", perception, bench_policy_options(c));
  CHECK_THROWS_WITH(p->decide(bad), Catch::Contains("reveal"));
}

TEST_CASE("belief: the push grid its sampled pushes snap onto", "[belief]") {
  // 1, 2, 4, ... cm: a proposed distance snaps down to the largest grid value within it, keeping
  // its sign; under the first value it is no push
  CHECK(snap_push_distance(0.037, 0.01) == 0.02);
  CHECK(snap_push_distance(-0.08, 0.01) == -0.08);
  CHECK(snap_push_distance(0.0799, 0.01) == 0.04);
  CHECK(snap_push_distance(0.009, 0.01) == 0.0);
  CHECK(snap_push_distance(0.05, 0.0) == 0.04);  // min_push_distance 0: a 1 cm base
  const std::vector<double> grid = push_distance_grid(0.01, 0.5);
  CHECK(grid == std::vector<double>{0.01, 0.02, 0.04, 0.08, 0.16, 0.32});
  for (double d : {0.013, 0.2, 0.33, -0.11})
    CHECK(std::count(grid.begin(), grid.end(), std::abs(snap_push_distance(d, 0.01))) == 1);
}

TEST_CASE("belief: occluded_sides continues a seen object behind the nearer one beside it",
          "[belief]") {
  // a box at the back whose right half is hidden by a nearer box, and the target behind both
  Scene scene;
  const TargetShape t = target_for_aspect_ratio(1.0);
  auto add = [&](ObjectKind kind, std::vector<Vec2> fp, double h, double x, double z) {
    scene.model.add_object(kind, fp, h, {90, 90, 90});
    scene.state.x.push_back(x);
    scene.state.z.push_back(z);
    scene.state.yaw.push_back(0);
  };
  add(ObjectKind::kTarget, box_footprint(t.width, t.depth), t.height, 0.0, 0.45);
  add(ObjectKind::kCuboid, box_footprint(0.08, 0.08), 0.10, 0.0, 0.25);    // the back box
  add(ObjectKind::kCuboid, box_footprint(0.06, 0.06), 0.10, 0.035, 0.10);  // the nearer one
  validate_scene(scene);
  const Observation obs = observe(scene);
  OraclePerception oracle(PoseGrid{}, OccupancyOptions{}, shared_cache());
  SceneEstimate est = estimate_objects(obs);
  clip_depths(est);
  REQUIRE(est.objects.size() == 2);
  // the back box: the estimate with the farther front
  const uint8_t back =
      est.objects[0].z_front > est.objects[1].z_front ? est.objects[0].label : est.objects[1].label;
  const std::vector<double> weights = uniform_weights(oracle.predict(obs));
  BeliefOptions off, on;
  off.samples = on.samples = 8;
  on.occluded_sides = true;
  const std::vector<BeliefSample> a = sample_shelves(obs, est, *shared_cache(), weights, off);
  const std::vector<BeliefSample> b = sample_shelves(obs, est, *shared_cache(), weights, on);
  REQUIRE(!a.empty());
  REQUIRE(!b.empty());
  auto right_edge = [&](const BeliefSample& s) {
    const int i = s.object_of_label(back);
    REQUIRE(i >= 0);
    return polygon_bounds(s.polygon(static_cast<size_t>(i))).max_x;
  };
  // off: every sample has the one seen shape; on: some continue it to the right, behind the
  // nearer box, and never past the 0.10 m the prior allows in all
  double widest = -1;
  for (const BeliefSample& s : a) CHECK(right_edge(s) == Approx(right_edge(a[0])));
  for (const BeliefSample& s : b) {
    widest = std::max(widest, right_edge(s));
    const int i = s.object_of_label(back);
    const Box2 box = polygon_bounds(s.polygon(static_cast<size_t>(i)));
    CHECK(box.max_x - box.min_x <= 0.10 + 1e-6);
    // the sample still renders to the observation (the widened part lies behind the nearer box)
    CHECK(rendered_object_match(obs, s) >= 0.9);
  }
  CHECK(widest > right_edge(a[0]) + 0.01);
}

// The exact search on a layout it knows: with the true layout as its one sample
// (`belief.source = simulator`), belief's exact search solves every Table I scene the optimum
// solves (privileged/optimal.hpp), within the same budget, with at most one push more. Its first
// push must be one of the observation's (a seen object; a push to contact as the samples' agreed
// push, snapped down onto the push grid, which loses at most half of the push), while the
// optimum may also push an object the observation does not show, and its later pushes include
// the candidates of observations a sample does not render. On these 200 scenes that costs one
// push on one scene (results/belief_exact.md: there the plan's second push is of an object still
// hidden at the next step). The bound checked: per scene at most one push more than the optimum,
// on at most 2 scenes in all, and never fewer (the optimum is a bound).
TEST_CASE("belief: with the true layout, the exact search solves what the optimum solves",
          "[belief][exact]") {
  BenchConfig c;
  apply_bench_config_json(c,
                          read_json_file(std::string(LAXRAY_SOURCE_DIR) + "/scenarios/table1.json"),
                          "scenarios/table1.json");
  c.policies = {"optimal", "belief"};
  c.belief_source = "simulator";
  c.policy.belief.samples = 1;
  c.policy.belief.search = BeliefSearch::kExact;
  finalize_bench_config(c);
  BenchRunOptions run;
  run.threads = 2;
  const BenchResult r = run_bench(c, run);
  std::map<std::pair<int, int>, const RolloutRecord*> optimum, belief;
  for (const RolloutRecord& x : r.rollouts)
    (x.policy == "optimal" ? optimum : belief)[{x.occluders, x.scene}] = &x;
  REQUIRE(optimum.size() == 200);
  REQUIRE(belief.size() == 200);
  int solved = 0, longer = 0;
  for (const auto& [key, o] : optimum) {
    const RolloutRecord& b = *belief.at(key);
    INFO("occluders " << key.first << ", scene " << key.second << ": optimum " << o->steps
                      << " pushes, belief " << b.steps);
    if (!o->success) continue;
    ++solved;
    CHECK(b.success);
    if (!b.success) continue;
    CHECK(b.steps <= c.max_actions);
    CHECK(b.steps <= o->steps + 1);
    // the optimum is a bound: every push belief takes is among its actions
    CHECK(b.steps >= o->steps);
    longer += b.steps > o->steps;
  }
  CHECK(solved == 200);
  CHECK(longer <= 2);
}
