// The readings of what the paper leaves open in its protocol and its policies, each against the
// default on a case whose answer can be checked by hand: how Table I's steps are counted
// (step_counting.hpp) and when the threshold is tested; DER-n executing its whole planned
// sequence (der.execute); M-DAR's undo of its last push (candidates.mdar_undo); DAR's and Scan's
// ties (candidates.area_ties, candidates.scan_ties).
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "hand_scenes.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/perception/predict.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/policies/search_memory.hpp"
#include "laxray/policies/policy.hpp"

using namespace laxray;
using namespace laxray::test;

namespace {

RolloutResult run(const Scene& scene, const std::string& policy, const PolicyOptions& options,
                  int max_actions = 10,
                  StepCounting::Threshold threshold = StepCounting::Threshold::kAfterPush) {
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  const std::unique_ptr<Policy> p = make_policy(policy, perception, options);
  RolloutConfig c;
  c.max_actions = max_actions;
  c.threshold = threshold;
  return run_rollout(scene, *p, c);
}

// the target right behind one box at the shelf's centre: the scene and the camera are symmetric
// about x = 0, so pushing the box either way is worth the same
Scene symmetric_scene() {
  Builder b;
  b.target(0.0, 0.40);
  b.box(-0.06, 0.06, 0.10);
  validate_scene(b.scene);
  return b.scene;
}

// two boxes one behind the other in front of the target: one push cannot reveal it
Scene two_deep_scene() {
  Builder b;
  b.target(0.0, 0.47);
  b.box(-0.06, 0.06, 0.10);
  b.box(-0.06, 0.06, 0.30);
  validate_scene(b.scene);
  return b.scene;
}

double visible_fraction(const Scene& scene) {
  Renderer r(scene.model);
  r.set_state(scene.state);
  Frame f;
  r.render(f);
  return target_visible_fraction(scene.model, scene.state, f);
}

bool same_action(const PushAction& a, const PushAction& b) {
  return a.label == b.label && a.side == b.side;
}

StepRecord step_moving(double distance) {
  StepRecord s;
  s.actual_distance = distance;
  return s;
}

}  // namespace

// counting: three pushes, the second of which moved nothing
TEST_CASE("step counting: the final observation and pushes that moved nothing", "[rollout]") {
  RolloutResult r;
  r.steps = {step_moving(0.12), step_moving(0.0), step_moving(-0.05)};
  StepCounting c;
  CHECK(counted_steps(r, c) == 3);  // ours: every executed push
  c.futile_pushes = false;
  CHECK(counted_steps(r, c) == 2);
  c.final_observation = true;
  CHECK(counted_steps(r, c) == 3);
  c.futile_pushes = true;
  CHECK(counted_steps(r, c) == 4);
  // a push of a micron moved something; one of rounding size did not
  r.steps = {step_moving(1e-6), step_moving(-1e-12)};
  CHECK(counted_steps(r, StepCounting{false, false}) == 1);
  // a bench record counts as told, the rollout itself is untouched
  const RolloutResult dar = run(two_deep_scene(), "dar", PolicyOptions{});
  REQUIRE(dar.success);
  StepCounting observations;
  observations.final_observation = true;
  const RolloutRecord plain = bench_rollout_record("dar", 2, 0, 1, dar);
  const RolloutRecord counted = bench_rollout_record("dar", 2, 0, 1, dar, observations);
  CHECK(plain.steps == static_cast<int>(dar.steps.size()));
  CHECK(counted.steps == plain.steps + 1);
  CHECK(counted.trace_hash == plain.trace_hash);
}

// the threshold after the budget's last push: tested (ours) or not
TEST_CASE("threshold check: a reveal by the last allowed push", "[rollout]") {
  const Scene scene = two_deep_scene();
  const RolloutResult free = run(scene, "dar", PolicyOptions{});
  REQUIRE(free.success);
  const int n = static_cast<int>(free.steps.size());
  REQUIRE(n >= 2);
  // a budget of exactly n pushes: the n-th reveals the target
  const RolloutResult after = run(scene, "dar", PolicyOptions{}, n);
  const RolloutResult before =
      run(scene, "dar", PolicyOptions{}, n, StepCounting::Threshold::kBeforePush);
  CHECK(after.success);
  CHECK(after.termination == "revealed");
  CHECK_FALSE(before.success);
  CHECK(before.termination == "budget");
  // the same pushes either way, and the target as visible at the end
  REQUIRE(before.steps.size() == after.steps.size());
  for (size_t i = 0; i < after.steps.size(); ++i)
    CHECK(before.steps[i].actual_distance == after.steps[i].actual_distance);
  CHECK(before.final_visible_fraction >= 0.9);
  // one push more in the budget: tested before that decision, a success in n pushes
  const RolloutResult more =
      run(scene, "dar", PolicyOptions{}, n + 1, StepCounting::Threshold::kBeforePush);
  CHECK(more.success);
  CHECK(more.steps.size() == static_cast<size_t>(n));
  CHECK(trace_hash(more) == trace_hash(free));
}

// DAR's ties: both pushes of the centred box move it clear of every column it hid, so both
// uncover all of P'_0; the first in candidate order pushes +x, the last -x
TEST_CASE("area ties: the first or the last of equal area reductions", "[policies]") {
  const Scene scene = symmetric_scene();
  const Observation obs = observe(scene);
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  const SceneEstimate est = estimate_objects(obs);
  const std::vector<PushAction> cands = candidate_pushes(obs, est);
  REQUIRE(cands.size() == 2);
  const std::vector<double> p = perception.predict(obs).p1d;
  const double a0 = area_reduction(*est.find(cands[0].label), cands[0], p);
  const double a1 = area_reduction(*est.find(cands[1].label), cands[1], p);
  REQUIRE(a0 > 0.5);
  REQUIRE(std::abs(a0 - a1) <= 1e-12);
  for (const char* name : {"dar", "mdar", "gupta"}) {
    INFO(name);
    PolicyOptions last;
    last.candidates.area_ties = CandidateOptions::Ties::kLast;
    const Decision first_d = make_policy(name, perception)->decide(obs);
    const Decision last_d = make_policy(name, perception, last)->decide(obs);
    REQUIRE(first_d.has_action);
    REQUIRE(last_d.has_action);
    CHECK(first_d.action.distance > 0);
    CHECK(last_d.action.distance < 0);
  }
}

// Scan's ties: the symmetric scene shows as many object pixels in each half, so its first side
// is a tie: +x (ours, the first in candidate order) or -x
TEST_CASE("scan ties: the first side when both halves are alike", "[policies]") {
  const Scene scene = symmetric_scene();
  const Observation obs = observe(scene);
  long left = 0, right = 0;
  for (size_t i = 0; i < obs.pixels(); ++i)
    if (obs.labels[i] != kNoObject)
      (static_cast<int>(i % obs.width()) < obs.width() / 2 ? left : right) += 1;
  REQUIRE(left == right);
  REQUIRE(left > 0);
  PolicyOptions last;
  last.candidates.scan_ties = CandidateOptions::Ties::kLast;
  const RolloutResult first_r = run(scene, "scan", PolicyOptions{});
  const RolloutResult last_r = run(scene, "scan", last);
  REQUIRE_FALSE(first_r.steps.empty());
  REQUIRE_FALSE(last_r.steps.empty());
  CHECK(first_r.steps[0].action.distance > 0);
  CHECK(last_r.steps[0].action.distance < 0);
  // mirror images: the same number of pushes, the same distances the other way
  REQUIRE(first_r.steps.size() == last_r.steps.size());
  CHECK(first_r.steps[0].actual_distance == Approx(-last_r.steps[0].actual_distance));
  CHECK(first_r.success == last_r.success);
}

// M-DAR's undo: with pushes a blade short the first push leaves room to push the box straight
// back, which M-DAR does (tests/test_policies.cpp); with mdar_undo next_best it pushes the other
// box instead
TEST_CASE("mdar undo: the best other push instead of undoing the last", "[policies]") {
  Builder b;
  b.target(0.12, 0.42);
  const int a = b.box(-0.17, -0.07, 0.10);
  const int c = b.box(0.04, 0.11, 0.10);
  validate_scene(b.scene);
  PolicyOptions margin;
  margin.candidates.blade_margin = true;
  PolicyOptions no_undo = margin;
  no_undo.candidates.mdar_undo = CandidateOptions::MdarUndo::kNextBest;
  const RolloutResult undo = run(b.scene, "mdar", margin);
  const RolloutResult next = run(b.scene, "mdar", no_undo);
  REQUIRE(undo.steps.size() >= 2);
  REQUIRE(next.steps.size() >= 2);
  CHECK(undo.steps[0].object == a);
  CHECK(next.steps[0].object == a);
  CHECK(undo.steps[1].object == a);
  CHECK(undo.steps[1].action.distance < 0);
  CHECK(next.steps[1].object == c);
  // no push of the next-best M-DAR undoes the one before it, and it reveals the target sooner
  for (size_t i = 1; i < next.steps.size(); ++i)
    CHECK_FALSE((next.steps[i].object == next.steps[i - 1].object &&
                 next.steps[i].action.side == -next.steps[i - 1].action.side));
  CHECK(next.success);
  CHECK(next.steps.size() < undo.steps.size());
  // DAR is not M-DAR: the option leaves it as it is
  CHECK(trace_hash(run(b.scene, "dar", margin)) == trace_hash(run(b.scene, "dar", no_undo)));
}

// DER-n's whole planned sequence: the second push is the plan's (its ĉ(t+2) checked by hand on
// the predicted observations), not a new plan's; DER-1's plan is one push, so nothing changes
TEST_CASE("der execute: the whole planned sequence before a new plan", "[der]") {
  PolicyOptions sequence;
  sequence.der.execute = DerOptions::Execute::kSequence;
  int differ = 0, checked = 0;
  for (int occluders : {3, 4, 5})
    for (int k = 0; k < 4; ++k) {
      GeneratorConfig g;
      g.occluders = occluders;
      const Scene scene = generate_scene(
          g, stream_key(4207, {static_cast<uint64_t>(occluders), static_cast<uint64_t>(k)}));
      CHECK(trace_hash(run(scene, "der1", sequence)) == trace_hash(run(scene, "der1", {})));
      const Observation obs0 = observe(scene);
      OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
      const std::unique_ptr<Policy> planned = make_policy("der2", perception, sequence);
      const std::unique_ptr<Policy> replanned = make_policy("der2", perception);
      const Decision d0 = planned->decide(obs0);
      const Decision r0 = replanned->decide(obs0);
      if (!d0.has_action) continue;
      CHECK(same_action(d0.action, r0.action));  // the same first decision
      const PolicyState state = planned->save_state();
      Scene after = scene;
      push_lateral(after.model, after.state, object_of_label(d0.action.label), d0.action.distance);
      if (visible_fraction(after) >= 0.9) continue;
      const Observation obs1 = observe(after);
      const Decision d1 = planned->decide(obs1);
      const Decision r1 = replanned->decide(obs1);
      if (!d1.has_action || state.count("der_plan") == 0) continue;
      // the plan's push: same object and side as planned on the predicted observation
      const std::vector<double>& plan = state.at("der_plan");
      REQUIRE(plan.size() == 2);
      if (d1.action.label != plan[0] || d1.action.side != plan[1]) continue;  // replanned
      CHECK(d1.score == d0.score);
      // ĉ(t+2) of (d0, the planned push) on the predicted observations is d0's score
      const std::vector<float> empty = empty_shelf_depth(obs0.camera, obs0.shelf);
      const Observation p1 = predict_after_push(obs0, empty, d0.action);
      const std::vector<double> h1 = history_min(
          perception.predict(obs0).p1d, perception.predict(p1, PredictMode::kHypothetical).p1d);
      const PushAction* planned_push = nullptr;
      const std::vector<PushAction> c1 = candidate_pushes(p1, estimate_objects(p1));
      for (const PushAction& a : c1)
        if (a.label == d1.action.label && a.side == d1.action.side) planned_push = &a;
      REQUIRE(planned_push != nullptr);
      const Observation p2 = predict_after_push(p1, empty, *planned_push);
      CHECK(
          paper_entropy(history_min(h1, perception.predict(p2, PredictMode::kHypothetical).p1d)) ==
          Approx(d0.score).margin(1e-9));
      // a policy restored from the saved state executes the same planned push
      const std::unique_ptr<Policy> restored = make_policy("der2", perception, sequence);
      restored->restore_state(state, "state");
      const Decision x1 = restored->decide(obs1);
      CHECK(x1.action.label == d1.action.label);
      CHECK(x1.action.side == d1.action.side);
      ++checked;
      differ += (d1.action.label != r1.action.label || d1.action.side != r1.action.side) ? 1 : 0;
    }
  CHECK(checked >= 4);
  CHECK(differ >= 1);  // somewhere the plan's second push is not what a new plan would take
}
