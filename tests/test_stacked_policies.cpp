// The stacked policies (docs/stacked.md, "Policies"): the candidate pick-and-places of a
// hand-made stacked scene, DARSS's and MCTSSS's rollouts on generated stacked scenes (no
// pick-and-place moves the target; the engine's outcomes counted), their determinism across
// threads, and DARSS with pushes only choosing as DAR does.
#include <catch2/catch.hpp>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hand_scenes.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/env_privileged.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/policies/lookahead.hpp"
#include "laxray/policies/pick_place_candidates.hpp"
#include "laxray/policies/stacked_pushes.hpp"
#include "suction_scenes.hpp"

using namespace laxray;
using laxray::test::Builder;
using laxray::test::stacked_camera;
using laxray::test::stacked_scene;
using Outcome = PickPlaceResult::Outcome;

namespace {

std::shared_ptr<const SilhouetteCache> cache_for(const Camera& camera) {
  return std::make_shared<const SilhouetteCache>(camera, Shelf{}, TargetShape{}, PoseGrid{});
}

}  // namespace

TEST_CASE("candidate pick-and-places of a hand-made stacked scene", "[stacked_policies]") {
  const Builder b = stacked_scene();
  const Observation obs = test::observe(b.scene);
  const SceneEstimate est = estimate_objects(obs);
  const uint8_t base = seg_id_of_object(0), cube = seg_id_of_object(1), tall = seg_id_of_object(2);
  // the bodies as estimated: the cube seen resting on the base, the base's top face seen
  const std::vector<BodyEstimate> bodies = estimate_bodies(obs, est);
  REQUIRE(bodies.size() == 3);
  const BodyEstimate& bb = bodies[0];
  const BodyEstimate& bc = bodies[1];
  CHECK(bb.label == base);
  CHECK(bc.label == cube);
  CHECK(seen_resting_on(bc, bb, 0.01));
  CHECK_FALSE(seen_resting_on(bb, bc, 0.01));
  CHECK(bb.top == Approx(0.10).margin(0.003));
  CHECK(bc.top == Approx(0.18).margin(0.003));
  CHECK(bc.base == Approx(0.10).margin(0.01));
  // the seen top face's far edge (the cube hides a little of it), not 0.10 + 0.20
  CHECK(bb.z_back > 0.18);
  CHECK(bb.z_back < 0.202);
  // A 2 x 2 floor grid: the cube (the only object with nothing on it that fits under the band:
  // the base carries it, the 0.20 m box reaches into its own band) to the front-left and the
  // front-right corners; the back-left corner is hidden by the cube itself, the back-right one
  // by the tall box; no top can hold its 0.08 m box less the margins (the base's seen top face is
  // under 0.10 deep, the tall box's 0.06).
  PickPlaceOptions options;
  options.floor_x = 2;
  options.floor_z = 2;
  const std::vector<PickPlaceCandidate> c = pick_place_candidates(obs, est, options);
  REQUIRE(c.size() == 2);
  for (const PickPlaceCandidate& k : c) {
    CHECK(k.action.label == cube);
    CHECK(k.action.onto == kNoObject);
    CHECK(k.placed.base == 0.0);
    CHECK(k.placed.z_front < 0.06);  // the front row
  }
  CHECK(c[0].placed.x_max < -0.1);  // front-left first (x inner)
  CHECK(c[1].placed.x_min > 0.1);
  // each one is placed by the engine: its estimate was on the safe side of the true rule
  for (const PickPlaceCandidate& k : c) {
    Env env;
    env.reset(b.scene, 1);
    env.observe();
    const EnvStep s = env.step(k.action);
    CHECK(s.outcome == Outcome::kPlaced);
    CHECK(support_of(env_state(env), 1) == -1);
  }
  (void)tall;
  // without restacking the set is the same; a finer grid adds floor spots only
  options.restack = false;
  CHECK(pick_place_candidates(obs, est, options).size() == 2);
  options = PickPlaceOptions{};
  for (const PickPlaceCandidate& k : pick_place_candidates(obs, est, options)) {
    CHECK(k.action.label == cube);
    CHECK(k.action.onto == kNoObject);
  }
}

TEST_CASE("level-aware pushes of a hand-made stacked scene", "[stacked_policies]") {
  const Builder b = stacked_scene();
  const Observation obs = test::observe(b.scene);
  const SceneEstimate est = estimate_objects(obs);
  const uint8_t base = seg_id_of_object(0), cube = seg_id_of_object(1);
  CandidateOptions candidates;
  // off: DAR's candidate pushes, which give the base and the cube no room (their estimated
  // boxes overlap in the floor plane)
  StackedPushOptions options;
  options.levels = false;
  options.chain = false;
  const std::vector<PushAction> dar = candidate_pushes(obs, est, candidates);
  const std::vector<PushAction> off = stacked_candidate_pushes(obs, est, candidates, options);
  REQUIRE(off.size() == dar.size());
  for (size_t k = 0; k < dar.size(); ++k) {
    CHECK(off[k].label == dar[k].label);
    CHECK(off[k].distance == dar[k].distance);
    CHECK(dar[k].label != base);
    CHECK(dar[k].label != cube);
  }
  // on: the base is pushed with the cube on it, the cube slides on the base up to its edge (the
  // cube's x in [-0.14, -0.06] on the base's [-0.20, 0]: 0.06 m either way)
  options.levels = true;
  bool base_push = false;
  int cube_pushes = 0;
  for (const StackedPush& p : stacked_pushes(obs, est, candidates, options)) {
    INFO("label " << int(p.action.label) << " distance " << p.action.distance);
    REQUIRE(p.moved.size() == p.shifts.size());
    CHECK(p.moved[0] == p.action.label);
    if (p.action.label == base) {
      base_push = true;
      CHECK(p.moved == std::vector<uint8_t>{base, cube});
    }
    if (p.action.label == cube) {
      ++cube_pushes;
      CHECK(p.moved.size() == 1);
      CHECK(std::fabs(p.action.distance) == Approx(0.06).margin(0.006));
      CHECK(p.action.q_shelf[1] == Approx(0.10 + candidates.blade_height).margin(0.01));
    }
    // the engine moves what the push is predicted to move, and keeps every stack valid
    Env env;
    env.reset(b.scene, 1);
    env.observe();
    const EnvStep r = env.step(p.action);
    CHECK(std::fabs(r.actual_distance) > 0.5 * std::fabs(p.action.distance));
    CHECK(std::fabs(r.actual_distance) <= std::fabs(p.action.distance) + 1e-9);
    CHECK(r.carried == static_cast<int>(p.moved.size()));
    validate_scene({b.scene.model, env_state(env)});
  }
  CHECK(base_push);
  CHECK(cube_pushes == 2);
}

TEST_CASE("chain pushes carry a seen row to the wall", "[stacked_policies]") {
  // three 0.08 m wide, 0.25 m tall floor boxes 2 cm apart, the target hidden behind them
  Builder b;
  b.scene.model.camera = stacked_camera();
  for (double x : {-0.18, -0.08, 0.02})
    b.add(ObjectKind::kCuboid, box_footprint(0.08, 0.06), x, 0.10, 0.25);
  b.target(-0.08, 0.30);
  validate_scene(b.scene);
  const Observation obs = test::observe(b.scene);
  const SceneEstimate est = estimate_objects(obs);
  CandidateOptions candidates;
  StackedPushOptions options;
  options.levels = true;
  options.chain = false;
  // without chains the first box runs only up to the second
  for (const StackedPush& p : stacked_pushes(obs, est, candidates, options))
    if (p.action.label == seg_id_of_object(0) && p.action.distance > 0)
      CHECK(p.action.distance == Approx(0.02).margin(0.004));
  options.chain = true;
  const StackedPush* chain = nullptr;
  std::vector<StackedPush> pushes = stacked_pushes(obs, est, candidates, options);
  for (const StackedPush& p : pushes)
    if (p.action.label == seg_id_of_object(0) && p.action.distance > 0 && p.moved.size() > 1)
      chain = &p;
  REQUIRE(chain);
  // it meets the second box after 2 cm and the third after 4 cm; the row then has the third
  // box's 0.19 m to the wall (x = 0.25): 0.23 m, the later ones moving less
  CHECK(chain->moved.size() == 3);
  CHECK(chain->action.distance == Approx(0.23).margin(0.008));
  CHECK(chain->shifts[0] > chain->shifts[1]);
  CHECK(chain->shifts[1] > chain->shifts[2]);
  Env env;
  env.reset(b.scene, 1);
  env.observe();
  const EnvStep r = env.step(chain->action);
  CHECK(r.carried == 3);
  CHECK(env_state(env).x[2] == Approx(0.21).margin(0.008));
  validate_scene({b.scene.model, env_state(env)});
}

TEST_CASE("the revisit rule remembers where moved objects stood", "[stacked_policies]") {
  const Builder b = stacked_scene();
  const Observation obs = test::observe(b.scene);
  const SceneEstimate est = estimate_objects(obs);
  const uint8_t cube = seg_id_of_object(1);
  PickPlaceMemory m;
  CHECK_FALSE(m.revisits(cube, 0, 0, 0.03, est));
  m.visit(cube, est);
  // back where it stood (a move of 0 from here), within 3 cm, and not with the rule off
  CHECK(m.revisits(cube, 0, 0, 0.03, est));
  CHECK(m.revisits(cube, 0.02, 0.01, 0.03, est));
  CHECK_FALSE(m.revisits(cube, 0.05, 0, 0.03, est));
  CHECK_FALSE(m.revisits(cube, 0, 0, 0, est));
  CHECK_FALSE(m.revisits(seg_id_of_object(0), 0, 0, 0.03, est));
  // kept in plan --state, and refused when malformed
  std::map<std::string, std::vector<double>> state;
  m.save(state);
  PickPlaceMemory back;
  back.restore(state, "state");
  REQUIRE(back.visited.size() == 1);
  CHECK(back.visited[0].label == cube);
  CHECK(back.visited[0].x == m.visited[0].x);
  state["pick_place_visited"].push_back(1);
  CHECK_THROWS_WITH(back.restore(state, "state"),
                    Catch::Contains("pick_place_visited: 3 numbers per place"));
}

namespace {

struct Counts {
  int picks = 0, placed = 0, refused = 0;
};

// an Env loop of `policy` on generated stacked scenes: after every pick-and-place the target is
// where it was before it; the pick-and-places' outcomes counted
Counts stacked_loop(const std::string& policy, int scenes, int budget) {
  GeneratorConfig g;
  g.stacked = true;
  Counts counts;
  std::shared_ptr<const SilhouetteCache> cache;
  for (int i = 0; i < scenes; ++i) {
    g.occluders = 5 + 3 * (i % 4);
    const Scene scene = generate_scene(g, 500 + static_cast<uint64_t>(i));
    if (!cache) cache = cache_for(scene.model.camera);
    OraclePerception perception(PoseGrid{}, OccupancyOptions{}, cache);
    PolicyOptions options;
    options.mctsss.simulations = 8;
    const std::unique_ptr<Policy> p = make_policy(policy, perception, options);
    Env env;
    env.reset(scene, 1);
    const int target = static_cast<int>(scene.model.object_count()) - 1;
    int t = 0;
    for (size_t k = 0; k < scene.model.object_count(); ++k)
      if (scene.model.kind[k] == ObjectKind::kTarget) t = static_cast<int>(k);
    (void)target;
    for (int s = 0; s < budget && !env.done(); ++s) {
      // where the target is before the step (a push may carry it, as in the flat world)
      const double tx = env_state(env).x[static_cast<size_t>(t)],
                   tz = env_state(env).z[static_cast<size_t>(t)];
      const Decision d = p->decide(env.observe());
      if (!d.has_action) break;
      const EnvStep r = env.step(d.chosen());
      if (d.kind == ActionKind::kPickPlace) {
        ++counts.picks;
        CHECK(r.object != t);
        if (r.outcome == Outcome::kPlaced) {
          ++counts.placed;
          CHECK(r.carried == 1);
        } else {
          ++counts.refused;
        }
        CHECK(env_state(env).x[static_cast<size_t>(t)] == tx);
        CHECK(env_state(env).z[static_cast<size_t>(t)] == tz);
      }
      validate_scene({scene.model, env_state(env)});
    }
  }
  return counts;
}

}  // namespace

TEST_CASE("darss and mctsss on generated stacked scenes: no pick-and-place moves the target",
          "[stacked_policies]") {
  for (const std::string policy : {"darss", "mctsss"}) {
    INFO(policy);
    const Counts c = stacked_loop(policy, 8, 6);
    // they do pick and place on stacked shelves, and the engine places most of what they choose
    CHECK(c.picks > 0);
    CHECK(c.placed > 0);
    CHECK(c.placed + c.refused == c.picks);
    WARN(policy << ": " << c.picks << " pick-and-places, " << c.placed << " placed");
  }
}

TEST_CASE("darss and mctsss are deterministic across threads, and darss with pushes only is dar",
          "[stacked_policies]") {
  GeneratorConfig g;
  g.stacked = true;
  g.occluders = 8;
  std::vector<Scene> scenes;
  for (uint64_t s = 0; s < 4; ++s) scenes.push_back(generate_scene(g, 900 + s));
  const auto cache = cache_for(scenes[0].model.camera);
  auto hashes = [&](const std::string& policy, const PolicyOptions& options) {
    std::vector<std::string> out(scenes.size());
    std::vector<std::thread> threads;
    for (size_t i = 0; i < scenes.size(); ++i)
      threads.emplace_back([&, i] {
        OraclePerception perception(PoseGrid{}, OccupancyOptions{}, cache);
        const std::unique_ptr<Policy> p = make_policy(policy, perception, options);
        RolloutConfig c;
        out[i] = trace_hash(run_rollout(scenes[i], *p, c));
      });
    for (std::thread& t : threads) t.join();
    return out;
  };
  // one thread; `actions_only`: the actions' records (the trace less the policy's name)
  auto serial = [&](const std::string& policy, const PolicyOptions& options,
                    bool actions_only = false) {
    std::vector<std::string> out;
    for (const Scene& s : scenes) {
      OraclePerception perception(PoseGrid{}, OccupancyOptions{}, cache);
      const std::unique_ptr<Policy> p = make_policy(policy, perception, options);
      RolloutConfig c;
      const RolloutResult r = run_rollout(s, *p, c);
      out.push_back(actions_only ? rollout_to_json(r, false)["actions"].dump() : trace_hash(r));
    }
    return out;
  };
  PolicyOptions options;
  options.mctsss.simulations = 8;
  for (const std::string policy : {"darss", "mctsss"}) {
    INFO(policy);
    CHECK(hashes(policy, options) == serial(policy, options));
  }
  // another mctsss seed may change the expansion order's ties, never the determinism
  PolicyOptions seeded = options;
  seeded.mctsss.seed = 7;
  CHECK(hashes("mctsss", seeded) == serial("mctsss", seeded));
  // the pushes-only ablation is DAR itself
  PolicyOptions pushes = options;
  pushes.darss.actions = StackedActions::kPushes;
  pushes.darss.pushes.levels = false;  // DAR's candidate pushes
  pushes.darss.pushes.chain = false;
  const std::vector<std::string> a = serial("darss", pushes, true);
  const std::vector<std::string> b = serial("dar", options, true);
  CHECK(a == b);
}

// MCTSSS's model of a level-aware push: the cube on the base moves with it, as the engine moves it
TEST_CASE("a predicted stacked push moves what it carries", "[stacked_policies]") {
  const Builder b = stacked_scene();
  const Observation obs = test::observe(b.scene);
  const SceneEstimate est = estimate_objects(obs);
  const uint8_t base = seg_id_of_object(0), cube = seg_id_of_object(1);
  StackedPushOptions options;
  options.chain = false;
  int checked = 0;
  for (const StackedPush& p : stacked_pushes(obs, est, CandidateOptions{}, options)) {
    if (p.action.label != base) continue;
    REQUIRE(p.moved == std::vector<uint8_t>{base, cube});
    ImagePrediction model;
    PixelRect changed, alone_changed;
    const Observation predicted = predict_stacked_push(model, obs, p, changed);
    const Observation alone = model.next(obs, p.action, alone_changed);
    Env env;
    env.reset(b.scene, 1);
    env.observe();
    env.step(p.action);
    const Observation actual = env.observe();
    // the cube's pixels: where the engine puts them, against each prediction
    auto agree = [&](const Observation& o) {
      int both = 0, either = 0;
      for (size_t q = 0; q < o.labels.size(); ++q) {
        const bool a = actual.labels[q] == cube, e = o.labels[q] == cube;
        both += a && e;
        either += a || e;
      }
      return either ? static_cast<double>(both) / either : 0.0;
    };
    INFO("side " << p.action.side << " shifts " << p.shifts[0] << ", " << p.shifts[1]);
    CHECK(p.shifts[1] != 0);
    CHECK(agree(predicted) > 0.8);
    CHECK(agree(alone) < agree(predicted) - 0.3);
    // the changed rectangle holds both moves, and the prediction equals obs outside it
    CHECK(changed.u0 <= alone_changed.u0);
    CHECK(changed.u1 >= alone_changed.u1);
    const int W = obs.width();
    for (size_t q = 0; q < obs.labels.size(); ++q) {
      const int u = static_cast<int>(q % W), v = static_cast<int>(q / W);
      if (u >= changed.u0 && u < changed.u1 && v >= changed.v0 && v < changed.v1) continue;
      REQUIRE(predicted.labels[q] == obs.labels[q]);
      REQUIRE(predicted.depth[q] == obs.depth[q]);
    }
    ++checked;
  }
  CHECK(checked == 2);
}
