// Rollouts: each termination rule, every policy on an easy scene and on a packed one, and the
// trace hash's determinism.
#include <algorithm>
#include <catch2/catch.hpp>
#include <memory>
#include <string>
#include <vector>

#include "laxray/bench/rollout.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/engine/scene.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/policies/policy.hpp"
#include "tests/hand_scenes.hpp"

using namespace laxray;

namespace {

const char* const kPolicies[] = {"scan", "gupta", "mdar", "dar", "der1", "der2", "der3"};

using test::Builder;
using test::shared_cache;

RolloutResult rollout(const Scene& scene, const std::string& policy, int max_actions = 10) {
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  const std::unique_ptr<Policy> p = make_policy(policy, perception);
  RolloutConfig config;
  config.max_actions = max_actions;
  return run_rollout(scene, *p, config);
}

// the target right behind one box, free room on both sides of it
Scene easy_scene() {
  Builder b;
  b.target(0.0, 0.40);
  b.box(-0.06, 0.06, 0.10);
  validate_scene(b.scene);
  return b.scene;
}

// five boxes wall to wall, 1 mm apart and 5 mm from the walls: no blade fits anywhere
Scene packed_scene() {
  Builder b;
  b.target(0.0, 0.45);
  for (int i = 0; i < 5; ++i) b.box(-0.245 + 0.098 * i, -0.245 + 0.098 * i + 0.097, 0.10);
  validate_scene(b.scene);
  return b.scene;
}

using test::observe;

}  // namespace

TEST_CASE("rollout: a target visible at t = 0 takes no step", "[rollout]") {
  Builder b;
  b.target(0.0, 0.40);
  b.box(0.12, 0.20, 0.10);
  validate_scene(b.scene);
  for (const char* name : kPolicies) {
    INFO(name);
    const RolloutResult r = rollout(b.scene, name);
    CHECK(r.termination == "revealed");
    CHECK(r.success);
    CHECK(r.steps.empty());
    CHECK(r.initial_visible_fraction >= 0.9);
    CHECK(r.final_visible_fraction == r.initial_visible_fraction);
  }
}

TEST_CASE("rollout: every policy reveals the target behind one box", "[rollout]") {
  const Scene scene = easy_scene();
  for (const char* name : kPolicies) {
    INFO(name);
    const RolloutResult r = rollout(scene, name);
    CHECK(r.initial_visible_fraction < 0.9);
    CHECK(r.termination == "revealed");
    CHECK(r.success);
    REQUIRE_FALSE(r.steps.empty());
    CHECK(r.steps.size() <= 3);
    CHECK(r.final_visible_fraction >= 0.9);
    CHECK(r.steps.back().visible_fraction == r.final_visible_fraction);
    for (const StepRecord& s : r.steps) {
      CHECK(s.object == 1);  // the only occluder
      CHECK(s.actual_distance == Approx(s.action.distance).margin(1e-6));
      CHECK(s.candidates > 0);
    }
  }
}

TEST_CASE("rollout: no candidate push ends the rollout, for every policy", "[rollout]") {
  const Scene scene = packed_scene();
  const Observation obs = observe(scene);
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  for (const char* name : kPolicies) {
    INFO(name);
    const Decision d = make_policy(name, perception)->decide(obs);
    CHECK_FALSE(d.has_action);
    CHECK(d.candidates == 0);
    const RolloutResult r = rollout(scene, name);
    CHECK(r.termination == "no_action");
    CHECK_FALSE(r.success);
    CHECK(r.steps.empty());
    CHECK(r.final_visible_fraction < 0.9);
  }
}

TEST_CASE("rollout: the action budget ends the rollout", "[rollout]") {
  // two boxes one behind the other, both in front of the target: one push cannot reveal it
  Builder b;
  b.target(0.0, 0.47);
  b.box(-0.06, 0.06, 0.10);
  b.box(-0.06, 0.06, 0.30);
  validate_scene(b.scene);
  for (const char* name : {"dar", "der1"}) {
    INFO(name);
    const RolloutResult one = rollout(b.scene, name, 1);
    CHECK(one.termination == "budget");
    CHECK_FALSE(one.success);
    CHECK(one.steps.size() == 1);
    CHECK(one.final_visible_fraction < 0.9);
    // with the default budget the same policy gets there
    const RolloutResult ten = rollout(b.scene, name, 10);
    CHECK(ten.termination == "revealed");
    CHECK(ten.steps.size() > 1);
  }
  const RolloutResult none = rollout(b.scene, "dar", 0);
  CHECK(none.termination == "budget");
  CHECK(none.steps.empty());
}

TEST_CASE("rollout: the same rollout twice gives the same trace hash", "[rollout]") {
  Builder b;
  b.target(0.0, 0.47);
  b.box(-0.06, 0.06, 0.10);
  b.box(-0.06, 0.06, 0.30);
  b.box(0.12, 0.18, 0.15);
  validate_scene(b.scene);
  for (const char* name : {"dar", "der2", "scan"}) {
    INFO(name);
    const RolloutResult r1 = rollout(b.scene, name), r2 = rollout(b.scene, name);
    CHECK(trace_hash(r1) == trace_hash(r2));
    CHECK(rollout_to_json(r1, false).dump() == rollout_to_json(r2, false).dump());
    // the hash sees the trace: a shorter budget changes it
    CHECK(trace_hash(rollout(b.scene, name, 1)) != trace_hash(r1));
  }
  CHECK(trace_hash(rollout(b.scene, "dar")) != trace_hash(rollout(b.scene, "mdar")));
}

// the push diagnostics (bench/rollout.hpp) of a trace: each push's stop, its chain (the pushed
// object first) and its unseen members; written with timing only, never part of the hash
TEST_CASE("rollout: push diagnostics describe each push and stay out of the hash", "[rollout]") {
  // a box pushed to the right runs into a second box hidden behind it, then the target
  Builder b;
  const int target = b.target(0.12, 0.30);
  b.box(-0.06, 0.06, 0.10);
  b.box(0.07, 0.10, 0.12, 0.03);  // right beside the front box, partly hidden by it
  validate_scene(b.scene);
  for (const char* name : kPolicies) {
    INFO(name);
    const RolloutResult r = rollout(b.scene, name);
    const Json with = rollout_to_json(r, true), without = rollout_to_json(r, false);
    REQUIRE(with["actions"].size() == r.steps.size());
    for (size_t i = 0; i < r.steps.size(); ++i) {
      const StepRecord& s = r.steps[i];
      CHECK((s.stop == "completed" || s.stop == "wall" || s.stop == "target"));
      REQUIRE_FALSE(s.chain.empty());
      CHECK(s.chain.front() == s.object);
      CHECK(static_cast<int>(s.chain.size()) >= s.carried);
      CHECK(s.chain_unseen <= static_cast<int>(s.chain.size()));
      // the paper's rule: the target can be carried; then it is in the chain
      const bool in_chain = std::find(s.chain.begin(), s.chain.end(), target) != s.chain.end();
      CHECK(s.target_carried == in_chain);
      CHECK(with["actions"][i]["chain"] == Json(s.chain));
      CHECK_FALSE(without["actions"][i].contains("chain"));
      CHECK_FALSE(without["actions"][i].contains("stop"));
    }
  }
}
