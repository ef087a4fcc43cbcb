// The caller-owned step loop: an Env loop written outside the harness gives the bench's trace
// hashes; BatchEnv gives the same results on 1 and 2 threads; an outside policy registered by
// name runs in the bench beside the built-in ones.
#include <xmmintrin.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/engine/batch_env.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/policies/policy.hpp"

using namespace laxray;

namespace {

// a rollout of `policy` written against Env only, recording what run_rollout records
RolloutResult env_loop(Env& env, Policy& policy) {
  RolloutResult r;
  r.policy = policy.name();
  r.initial_visible_fraction = env.visible_fraction();
  r.termination = "budget";
  policy.reset();
  while (!env.done()) {
    const Decision d = policy.decide(env.observe());
    if (!d.has_action) {
      r.termination = "no_action";
      break;
    }
    r.steps.push_back(step_record(d, env.step(d.action), 0));
  }
  if (env.revealed()) r.termination = "revealed";
  r.final_visible_fraction = env.visible_fraction();
  r.success = r.termination == "revealed";
  return r;
}

// an outside policy that decides as DAR does, under its own name: its rollouts must equal
// DAR's on the same scenes
class FirstPush : public Policy {
 public:
  explicit FirstPush(Perception& p, const PolicyOptions& o) : dar_(make_policy("dar", p, o)) {}
  std::string name() const override { return "first_push"; }
  void reset() override { dar_->reset(); }
  Decision decide(const Observation& obs) override { return dar_->decide(obs); }

 private:
  std::unique_ptr<Policy> dar_;
};

}  // namespace

TEST_CASE("an Env loop gives run_bench_rollout's trace hash", "[env]") {
  BenchConfig cfg;
  cfg.policies = {"scan", "gupta", "mdar", "dar", "der1"};
  cfg.occluders = {2, 4};
  cfg.scenes = 2;
  finalize_bench_config(cfg);
  std::vector<std::shared_ptr<const SilhouetteCache>> caches;
  for (const BenchTask& t : bench_tasks(cfg)) {
    const std::string& name = cfg.policies[static_cast<size_t>(t.policy)];
    const int occ = cfg.occluders[static_cast<size_t>(t.occluders_index)];
    const Scene scene = generate_bench_scene(cfg, occ, t.scene_seed);
    const size_t c = bench_silhouette_cache(caches, scene, cfg.pose_grid);
    const RolloutResult ref =
        run_bench_rollout(cfg, name, scene, t.scene_seed, caches[c], nullptr, false);
    Env env;
    env.reset(t.scene_seed, occ, cfg.generator);
    OraclePerception perception(cfg.pose_grid, cfg.occupancy, caches[c]);
    std::unique_ptr<Policy> policy = make_policy(name, perception);
    INFO(name << " " << occ << " occluders, scene " << t.scene);
    CHECK(trace_hash(env_loop(env, *policy)) == trace_hash(ref));
  }
}

TEST_CASE("Env rejects steps before reset and after done", "[env]") {
  Env env;
  CHECK_THROWS_WITH(env.observe(), Catch::Contains("before reset"));
  EnvConfig c;
  c.max_actions = 0;
  Env none(c);
  none.reset(7, 2);
  CHECK(none.done());
  CHECK_THROWS_WITH(none.step(PushAction{}), Catch::Contains("after done"));
  CHECK_THROWS_WITH(Env(EnvConfig{-1}), Catch::Contains("max_actions"));
}

TEST_CASE("BatchEnv gives the same results on 1 and 2 threads", "[env]") {
  const int n = 4;
  const std::vector<uint64_t> seeds = {bench_scene_seed(0, 4, 0), bench_scene_seed(0, 4, 1),
                                       bench_scene_seed(0, 6, 0), bench_scene_seed(0, 6, 1)};
  const std::vector<int> occluders = {4, 4, 6, 6};
  auto run = [&](int threads) {
    BatchEnv batch(n, EnvConfig{}, threads);
    batch.reset(seeds.data(), occluders.data());
    std::vector<std::unique_ptr<OraclePerception>> perceptions;
    std::vector<std::unique_ptr<Policy>> policies;
    for (int i = 0; i < n; ++i) {
      perceptions.push_back(std::make_unique<OraclePerception>());
      policies.push_back(make_policy("dar", *perceptions.back()));
    }
    std::vector<double> trace;
    std::vector<Observation> obs;
    std::vector<uint8_t> done(n, 0), active(n, 0);
    std::vector<int> object(n);
    std::vector<double> visible(n);
    for (int t = 0; t < 10; ++t) {
      batch.observe(obs);
      std::vector<PushAction> pushes(n);
      for (int i = 0; i < n; ++i) {
        if (done[static_cast<size_t>(i)]) continue;
        const Decision d = policies[static_cast<size_t>(i)]->decide(obs[static_cast<size_t>(i)]);
        active[static_cast<size_t>(i)] = d.has_action;
        pushes[static_cast<size_t>(i)] = d.action;
      }
      BatchStepOut out;
      out.object = object.data();
      out.visible_fraction = visible.data();
      out.done = done.data();
      batch.step(pushes.data(), active.data(), out);
      for (int i = 0; i < n; ++i) {
        trace.push_back(object[static_cast<size_t>(i)]);
        trace.push_back(visible[static_cast<size_t>(i)]);
      }
    }
    return trace;
  };
  const std::vector<double> one = run(1);
  CHECK(one == run(2));
  // the batch pushed something: not all objects -1
  int pushed = 0;
  for (size_t k = 0; k < one.size(); k += 2) pushed += one[k] >= 0;
  CHECK(pushed > 0);
}

TEST_CASE("a registered policy runs in the bench beside the built-in ones", "[env]") {
  register_policy("first_push", [](Perception& p, const PolicyOptions& o) {
    return std::make_unique<FirstPush>(p, o);
  });
  BenchConfig cfg;
  cfg.policies = {"dar", "first_push"};
  cfg.occluders = {2};
  cfg.scenes = 3;
  const BenchResult r = run_bench(cfg);
  REQUIRE(r.rollouts.size() == 6);
  // the same scenes, and (DAR underneath) the same rollouts
  for (int k = 0; k < 3; ++k) {
    CHECK(r.rollouts[static_cast<size_t>(k)].policy == "dar");
    CHECK(r.rollouts[static_cast<size_t>(3 + k)].policy == "first_push");
    CHECK(r.rollouts[static_cast<size_t>(k)].scene_seed ==
          r.rollouts[static_cast<size_t>(3 + k)].scene_seed);
    CHECK(r.rollouts[static_cast<size_t>(k)].steps == r.rollouts[static_cast<size_t>(3 + k)].steps);
  }
  CHECK_THROWS_WITH(register_policy("dar", nullptr), Catch::Contains("built-in"));
  CHECK_THROWS_WITH(register_policy("der4", nullptr), Catch::Contains("built-in"));
  CHECK_THROWS_WITH(register_policy("Bad-Name", nullptr), Catch::Contains("[a-z0-9_]"));
  OraclePerception probe;
  CHECK_THROWS_WITH(make_policy("nope", probe), Catch::Contains("first_push"));
  CHECK(unregister_policy("first_push"));
  CHECK_THROWS_WITH(make_policy("first_push", probe), Catch::Contains("unknown policy"));
}

TEST_CASE("Env and BatchEnv refuse bad pushes and change nothing", "[env]") {
  const int n = 3;
  const std::vector<uint64_t> seeds = {bench_scene_seed(0, 4, 0), bench_scene_seed(0, 4, 1),
                                       bench_scene_seed(0, 4, 2)};
  const std::vector<int> occluders = {4, 4, 4};
  BatchEnv batch(n, EnvConfig{}, 2);
  batch.reset(seeds.data(), occluders.data());
  std::vector<Observation> obs;
  batch.observe(obs);
  std::vector<PushAction> pushes(n);
  for (int i = 0; i < n; ++i) {
    OraclePerception perception;
    pushes[static_cast<size_t>(i)] =
        make_policy("dar", perception)->decide(obs[static_cast<size_t>(i)]).action;
  }
  // a NaN distance in env 0: nothing is stepped, not even the valid envs 1 and 2
  std::vector<PushAction> bad = pushes;
  bad[0].distance = std::nan("");
  BatchStepOut out;
  CHECK_THROWS_WITH(batch.step(bad.data(), nullptr, out),
                    Catch::Contains("env 0") && Catch::Contains("finite"));
  for (int i = 0; i < n; ++i) CHECK(batch.env(i).steps() == 0);
  // a label the observation does not show, label 0, no observe() since the last step
  Env& env = batch.env(1);
  PushAction unseen = pushes[1];
  unseen.label = 200;
  CHECK_THROWS_WITH(env.step(unseen), Catch::Contains("not shown"));
  unseen.label = kNoObject;
  CHECK_THROWS_WITH(env.step(unseen), Catch::Contains("names no object"));
  env.step(pushes[1]);
  CHECK_THROWS_WITH(env.step(pushes[1]), Catch::Contains("without an observe"));
  CHECK(env.steps() == 1);
  CHECK_THROWS_WITH(batch.env(3), Catch::Contains("out of [0, 3)"));
  CHECK_THROWS_WITH(batch.env(-1), Catch::Contains("out of [0, 3)"));
  // a reset that fails for one env leaves them all as they were
  const std::vector<int> negative = {4, -1, 4};
  CHECK_THROWS(batch.reset(seeds.data(), negative.data()));
  CHECK(batch.env(1).steps() == 1);
}

// Embree wants flush-to-zero / denormals-are-zero while it traces; the renderer turns them on
// for its own scope only, so a caller's arithmetic after any env call keeps IEEE subnormals
TEST_CASE("Env and BatchEnv leave the caller's floating-point mode as it was", "[env]") {
  // the MXCSR's control bits: FTZ (15), rounding (13-14), exception masks (7-12), DAZ (6);
  // the low six bits are sticky exception flags that any arithmetic may raise
  const unsigned control = 0xFFC0u;
  const unsigned before = _mm_getcsr() & control;
  REQUIRE((before & (_MM_FLUSH_ZERO_ON | 0x0040u)) == 0);  // the test starts in IEEE mode
  const auto subnormals_kept = [] {
    volatile double tiny = 1e-310;  // subnormal
    volatile double one = 1.0;
    return tiny * one != 0.0 && tiny + 0.0 == 1e-310;
  };
  Env env;
  CHECK((_mm_getcsr() & control) == before);
  env.reset(bench_scene_seed(0, 6, 0), 6);
  CHECK((_mm_getcsr() & control) == before);
  const Observation obs = env.observe();
  OraclePerception perception;
  const Decision d = make_policy("dar", perception)->decide(obs);
  if (d.has_action) env.step(d.action);
  CHECK((_mm_getcsr() & control) == before);
  CHECK(subnormals_kept());
  BatchEnv batch(2, EnvConfig{}, 2);
  const uint64_t seeds[2] = {bench_scene_seed(0, 4, 0), bench_scene_seed(0, 4, 1)};
  const int occluders[2] = {4, 4};
  batch.reset(seeds, occluders);
  std::vector<Observation> observations;
  batch.observe(observations);
  CHECK((_mm_getcsr() & control) == before);
  CHECK(subnormals_kept());
}
