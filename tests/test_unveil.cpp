// Unveil (policies/unveil.hpp, policy_unveil.cpp): pose costs and values on hand-built scenes,
// the incremental costs against the full ones, depth clipping, the score against its
// definition, the sweep rule's first push, determinism over thread counts, and scenes of the
// Table I protocol at 8 occluders that DAR fails and unveil solves.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/perception/predict.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/policies/policy_common.hpp"
#include "laxray/policies/unveil.hpp"
#include "tests/hand_scenes.hpp"

using namespace laxray;

namespace {

using test::Builder;
using test::observe;
using test::shared_cache;

// the grid pose nearest to (x, z) at yaw 0
int nearest_pose(double x, double z) {
  const SilhouetteCache& c = *shared_cache();
  int best = -1;
  double best_d = INFINITY;
  for (int i = 0; i < c.grid().size(); ++i) {
    const TargetPose p = grid_pose(c.grid(), c.shelf(), c.target(), i);
    const double d = std::hypot(p.x - x, p.z - z) + std::abs(std::sin(p.yaw));
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

std::vector<uint8_t> movable_only(std::initializer_list<int> objects) {
  std::vector<uint8_t> m(256, 0);
  for (int o : objects) m[static_cast<size_t>(kSegObjectBase + o)] = 1;
  return m;
}

}  // namespace

// (the target stands at the pose tested) one box hides the pose: cost 1; two boxes each hiding
// about half of it: cost 2; an empty shelf in front: cost 0; a box that cannot move: unreachable
TEST_CASE("unveil: pose costs on hand-built scenes", "[unveil]") {
  const SilhouetteCache& cache = *shared_cache();
  const int pose = nearest_pose(0.0, 0.40);
  const double tol = 0.005, visible = 0.9;
  {
    Builder b;
    b.target(0.0, 0.40);
    const int wide = b.box(-0.10, 0.10, 0.10);
    const Observation obs = observe(b.scene);
    CHECK(pose_cost(obs, cache, pose, tol, visible) == 1);
    const std::vector<uint8_t> none = movable_only({});
    const std::vector<uint8_t> it = movable_only({wide});
    CHECK(pose_cost(obs, cache, pose, tol, visible, &none) == kUnreachable);
    CHECK(pose_cost(obs, cache, pose, tol, visible, &it) == 1);
  }
  {
    Builder b;
    b.target(0.0, 0.40);
    const int left = b.box(-0.10, -0.002, 0.10);
    b.box(0.002, 0.10, 0.10);
    const Observation obs = observe(b.scene);
    CHECK(pose_cost(obs, cache, pose, tol, visible) == 2);
    // only the left box can move: the right one keeps about half of the pose hidden
    const std::vector<uint8_t> one = movable_only({left});
    CHECK(pose_cost(obs, cache, pose, tol, visible, &one) == kUnreachable);
    // revealed means at least `visible`: with 0.4 one box moved away is enough
    CHECK(pose_cost(obs, cache, pose, tol, 0.4) == 1);
  }
  {
    Builder b;
    b.target(0.0, 0.40);
    b.box(0.15, 0.22, 0.10);
    const Observation obs = observe(b.scene);
    CHECK(pose_cost(obs, cache, pose, tol, visible) == 0);
  }
}

TEST_CASE("unveil: a pose's value", "[unveil]") {
  UnveilOptions o;  // object_weight 0.5, discount 0.95
  UnveilSearch s(*shared_cache(), CandidateOptions{}, o);
  CHECK(s.pose_value(0, 1) == 1.0);
  CHECK(s.pose_value(1, 1) == 0.5);
  CHECK(s.pose_value(2, 1) == 0.25);
  CHECK(s.pose_value(2, 2) == Approx(0.95 * 0.25));
  CHECK(s.pose_value(kUnreachable, 1) == 0.0);
  UnveilOptions bad = o;
  bad.object_weight = 1.0;
  CHECK_THROWS_AS(validate_unveil_options(bad, "unveil"), Error);
  bad = o;
  bad.horizon = 0;
  CHECK_THROWS_WITH(validate_unveil_options(bad, "s.unveil"), Catch::Contains("s.unveil.horizon"));
}

// the incremental costs equal the full ones along chains of predicted pushes
TEST_CASE("unveil: pose_costs_update equals pose_costs", "[unveil]") {
  const SilhouetteCache& cache = *shared_cache();
  for (uint64_t seed : {3u, 8u}) {
    BenchConfig cfg;
    const Scene scene = generate_bench_scene(cfg, 8, seed);
    Observation obs = observe(scene);
    std::vector<int> poses;
    for (int i = 0; i < cache.grid().size(); i += 3) poses.push_back(i);
    std::vector<int> costs = pose_costs(obs, cache, poses, 0.005, 0.9);
    const std::vector<float> empty = empty_shelf_depth(obs.camera, obs.shelf);
    for (int step = 0; step < 3; ++step) {
      const std::vector<PushAction> pushes = candidate_pushes(obs, estimate_objects(obs));
      if (pushes.empty()) break;
      PixelRect changed;
      const Observation next = predict_after_push(
          obs, empty, pushes[static_cast<size_t>(step) % pushes.size()], &changed);
      const std::vector<int> inc =
          pose_costs_update(next, cache, poses, 0.005, 0.9, costs, changed);
      CHECK(inc == pose_costs(next, cache, poses, 0.005, 0.9));
      obs = next;
      costs = inc;
    }
  }
}

TEST_CASE("unveil: clip_depths stops an object at a surface seen behind it", "[unveil]") {
  SceneEstimate est;
  ObjectEstimate a, b, c;
  a.label = 2, a.x_min = -0.05, a.x_max = 0.05, a.z_front = 0.10, a.z_back = 0.20;
  b.label = 3, b.x_min = 0.02, b.x_max = 0.10, b.z_front = 0.15, b.z_back = 0.23;
  c.label = 4, c.x_min = 0.12, c.x_max = 0.20, c.z_front = 0.12, c.z_back = 0.20;
  est.objects = {a, b, c};
  clip_depths(est);
  CHECK(est.objects[0].z_back == 0.15);  // b is seen behind a, overlapping it laterally
  CHECK(est.objects[1].z_back == 0.23);  // a is in front of b, not behind it
  CHECK(est.objects[2].z_back == 0.20);  // nothing overlaps c
  // the seen target counts as a surface behind
  est.target_seen = true;
  est.target.x_min = 0.13, est.target.x_max = 0.15, est.target.z_front = 0.17;
  clip_depths(est);
  CHECK(est.objects[2].z_back == 0.17);
}

// the score of each first push (horizon 1) is the mean over the poses of the value of the
// pose's cost in the predicted observation, with that observation's movable objects
TEST_CASE("unveil: scores follow their definition", "[unveil]") {
  const SilhouetteCache& cache = *shared_cache();
  BenchConfig cfg;
  const Scene scene = generate_bench_scene(cfg, 6, 21);
  const Observation obs = observe(scene);
  OraclePerception oracle(PoseGrid{}, OccupancyOptions{}, shared_cache());
  const Occupancy occ = oracle.predict(obs);
  std::vector<int> poses;
  for (int i = 0; i < cache.grid().size(); ++i)
    if (occ.consistent[static_cast<size_t>(i)]) poses.push_back(i);
  REQUIRE(poses.size() > 10);
  const std::vector<PushAction> first = candidate_pushes(obs, estimate_objects(obs));
  REQUIRE(first.size() > 2);
  UnveilOptions o;
  o.clip_depths = false;  // the plain candidates at the predicted observations too
  UnveilSearch search(cache, CandidateOptions{}, o);
  const std::vector<double> scores = search.scores(obs, poses, first);
  const std::vector<float> empty = empty_shelf_depth(obs.camera, obs.shelf);
  for (size_t k = 0; k < first.size(); ++k) {
    const Observation next = predict_after_push(obs, empty, first[k]);
    const SceneEstimate est = estimate_objects(next);
    std::vector<uint8_t> movable(256, 0);
    for (const PushAction& a : candidate_pushes(next, est))
      if (!covers_seen_target_more(est, *est.find(a.label), a)) movable[a.label] = 1;
    double sum = 0;
    for (int p : poses) {
      const int cost = pose_cost(next, cache, p, 0.005, 0.9, &movable);
      sum += cost >= kUnreachable ? 0.0 : std::pow(0.5, cost);
    }
    CHECK(scores[k] == Approx(sum / static_cast<double>(poses.size())).epsilon(1e-12));
  }
}

TEST_CASE("unveil: a name make_policy, the registry and bench options know", "[unveil]") {
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  CHECK(make_policy("unveil", perception)->name() == "unveil");
  CHECK_THROWS_WITH(register_policy("unveil", nullptr), Catch::Contains("built-in"));
  BenchConfig c;
  apply_bench_config_json(
      c, Json::parse(R"({"unveil": {"horizon": 2, "sweep": false, "pose_gain": false}})"), "s");
  CHECK(c.policy.unveil.horizon == 2);
  CHECK_FALSE(c.policy.unveil.sweep);
  CHECK_FALSE(c.policy.unveil.pose_gain);
  CHECK(bench_config_to_json(c)["unveil"]["pose_gain"] == false);
  CHECK(bench_config_to_json(c)["unveil"]["horizon"] == 2);
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"unveil": {"nope": 1}})"), "s"),
                    Catch::Contains("nope"));
  CHECK_THROWS_WITH(apply_bench_config_json(c, Json::parse(R"({"unveil": {"horizon": 9}})"), "s"),
                    Catch::Contains("s.unveil.horizon"));
}

// the same rollouts for 1 and 2 threads, and the same again on a second run
TEST_CASE("unveil: results do not depend on the thread count", "[unveil]") {
  BenchConfig c;
  c.policies = {"unveil"};
  c.occluders = {2, 8};
  c.scenes = 3;
  c.seed = 5;
  BenchRunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const BenchResult a = run_bench(c, one), b = run_bench(c, two), again = run_bench(c, two);
  REQUIRE(a.rollouts.size() == 6);
  const Json ja = bench_result_json(a.config, a.rollouts, Json(), true);
  CHECK(ja.dump() == bench_result_json(b.config, b.rollouts, Json(), true).dump());
  CHECK(ja.dump() == bench_result_json(again.config, again.rollouts, Json(), true).dump());
}

// Table I's 8-occluder scenes (seed 0) that DAR fails within 10 pushes: unveil reveals the
// target in each (a regression of the policy fails this)
TEST_CASE("unveil: solves 8-occluder Table I scenes that DAR fails", "[unveil]") {
  BenchConfig cfg;  // the Table I protocol (the paper's rules): seed 0, 10 actions, 90 % revealed
  std::vector<std::shared_ptr<const SilhouetteCache>> caches;
  for (int k : {4, 15, 24}) {
    INFO("scene " << k);
    const uint64_t seed = bench_scene_seed(cfg.seed, 8, k);
    const Scene scene = generate_bench_scene(cfg, 8, seed);
    const auto cache = caches[bench_silhouette_cache(caches, scene, cfg.pose_grid)];
    const RolloutResult dar = run_bench_rollout(cfg, "dar", scene, seed, cache, nullptr, false);
    const RolloutResult unveil =
        run_bench_rollout(cfg, "unveil", scene, seed, cache, nullptr, false);
    CHECK_FALSE(dar.success);
    CHECK(unveil.success);
  }
}
