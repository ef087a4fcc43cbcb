// Belief's particles (`belief.particles`, policies/belief.hpp): moved by the engine's push, dropped
// where they contradict the new observation, topped up to the sample count, kept in the policy's
// state, and the same on any thread count.
#include <catch2/catch.hpp>

#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/io/policy_state.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/policies/belief.hpp"
#include "laxray/policies/unveil.hpp"
#include "laxray/privileged/true_belief.hpp"
#include "tests/hand_scenes.hpp"

using namespace laxray;
using namespace laxray::test;

namespace {

// the scene's true layout as a particle (labels for the objects `obs` shows), its target at `pose`
BeliefSample true_particle(const Scene& scene, const Observation& obs, int pose) {
  TrueBelief truth(scene.model);
  truth.set_state(scene.state);
  BeliefSample p = truth.samples(obs).at(0);
  p.pose = pose;
  return p;
}

// a push of the object with `label` by `distance` (signed along x), as a policy names it
PushAction push_of(uint8_t label, double distance) {
  PushAction a;
  a.label = label;
  a.side = distance > 0 ? -1 : 1;
  a.distance = distance;
  return a;
}

// a particle's polygon i against the engine's footprint of object i
void check_same_footprints(const BeliefSample& p, const Scene& scene) {
  for (size_t i = 0; i < scene.model.object_count(); ++i) {
    const std::vector<Vec2> w = world_footprint(scene.model, scene.state, i);
    const PolygonView q = p.polygon(i);
    REQUIRE(q.n == w.size());
    for (size_t k = 0; k < q.n; ++k) {
      INFO("object " << i << " vertex " << k);
      CHECK(q.v[k].x == Approx(w[k].x).margin(1e-12));
      CHECK(q.v[k].z == Approx(w[k].z).margin(1e-12));
    }
  }
}

}  // namespace

TEST_CASE("belief particles: moved by a push as the engine moves the same layout", "[belief]") {
  // a chain: box a pushed right meets box b, which meets the target
  Builder b;
  const int a = b.box(-0.22, -0.14, 0.15);
  const int c = b.box(-0.10, -0.02, 0.16);
  b.target(0.08, 0.16);
  b.box(0.10, 0.18, 0.40);  // out of the chain's way
  const Observation obs = observe(b.scene);
  const uint8_t label = seg_id_of_object(a);
  SECTION("a push that carries another object") {
    std::vector<BeliefSample> particles{true_particle(b.scene, obs, 7)};
    move_particles(particles, obs, push_of(label, 0.06));
    push_lateral(b.scene.model, b.scene.state, a, 0.06);
    REQUIRE(particles.size() == 1);
    CHECK(b.scene.state.x[static_cast<size_t>(c)] > -0.06 + 1e-3);  // b was carried
    check_same_footprints(particles[0], b.scene);
    CHECK(particles[0].pose == 7);  // the target stayed where it was
  }
  SECTION("a push that carries the target off its pose") {
    std::vector<BeliefSample> particles{true_particle(b.scene, obs, 7)};
    move_particles(particles, obs, push_of(label, 0.16));
    push_lateral(b.scene.model, b.scene.state, a, 0.16);
    REQUIRE(particles.size() == 1);
    check_same_footprints(particles[0], b.scene);
    CHECK(particles[0].pose == -1);
  }
  SECTION("a particle without the pushed object is dropped") {
    std::vector<BeliefSample> particles{true_particle(b.scene, obs, 7)};
    move_particles(particles, obs, push_of(200, 0.06));
    CHECK(particles.empty());
  }
}

TEST_CASE("belief particles: one that contradicts the new observation is dropped", "[belief]") {
  // a box in front of the target, pushed 10 cm right; a small hidden box behind it
  Builder b;
  b.target(0.0, 0.35);
  const int box = b.box(-0.06, 0.04, 0.12);
  const Observation before = observe(b.scene);
  const uint8_t label = seg_id_of_object(box);
  BeliefSample truth = true_particle(b.scene, before, 0);
  // the hidden box: unseen before the push (behind the box), and not in the push's way
  const std::vector<Vec2> hidden_fp =
      place_footprint({box_footprint(0.03, 0.03).data(), 4}, -0.01, 0.22, 0.0);
  REQUIRE(prism_hidden(before, {hidden_fp.data(), hidden_fp.size()}, 0.05, 0.005));
  BeliefSample with_hidden = truth;
  with_hidden.offset.push_back(static_cast<uint32_t>(with_hidden.world.size()));
  with_hidden.count.push_back(4);
  with_hidden.world.insert(with_hidden.world.end(), hidden_fp.begin(), hidden_fp.end());
  with_hidden.height.push_back(0.05);
  with_hidden.label.push_back(kNoObject);
  with_hidden.hidden = 1;

  push_lateral(b.scene.model, b.scene.state, box, 0.10);
  const Observation after = observe(b.scene);
  const std::vector<double> possible{1.0}, ruled_out{0.0};
  std::vector<BeliefSample> moved{truth, with_hidden, truth};
  move_particles(moved, before, push_of(label, 0.10));
  // the third predicts a push of 4 cm: the box renders where the observation sees the shelf
  std::vector<BeliefSample> short_push{truth};
  move_particles(short_push, before, push_of(label, 0.04));
  REQUIRE(moved.size() == 3);
  // the true layout, moved by the push that was made, agrees
  CHECK(particle_agrees(after, moved[0], possible, 0.005));
  // ... but not where the oracle no longer finds its target's pose consistent
  CHECK_FALSE(particle_agrees(after, moved[0], ruled_out, 0.005));
  // the hidden box is in view once the box has moved away
  CHECK_FALSE(prism_hidden(after, {hidden_fp.data(), hidden_fp.size()}, 0.05, 0.005));
  CHECK_FALSE(particle_agrees(after, moved[1], possible, 0.005));
  // the seen box where the push did not take it
  CHECK_FALSE(particle_agrees(after, short_push[0], possible, 0.005));
  // a hidden object the push did not reveal stays hidden, and the refit keeps it
  BeliefSample still_hidden = truth;
  const std::vector<Vec2> far_fp =
      place_footprint({box_footprint(0.03, 0.03).data(), 4}, -0.005, 0.45, 0.0);
  const bool far_hidden = prism_hidden(after, {far_fp.data(), far_fp.size()}, 0.05, 0.005);
  REQUIRE(far_hidden);  // behind the target, seen from the camera
  still_hidden.offset.push_back(static_cast<uint32_t>(still_hidden.world.size()));
  still_hidden.count.push_back(4);
  still_hidden.world.insert(still_hidden.world.end(), far_fp.begin(), far_fp.end());
  still_hidden.height.push_back(0.05);
  still_hidden.label.push_back(kNoObject);
  still_hidden.hidden = 1;
  std::vector<BeliefSample> kept{still_hidden};
  move_particles(kept, before, push_of(label, 0.10));
  REQUIRE(particle_agrees(after, kept[0], possible, 0.005));
  SceneEstimate est = estimate_objects(after);
  clip_depths(est);
  const std::vector<BeliefSample> refit = refit_particles(after, est, kept);
  REQUIRE(refit.size() == 1);
  // the seen box is the new observation's fit, then the target, then the hidden box unchanged
  REQUIRE(refit[0].object_count() == est.objects.size() + 2);
  CHECK(refit[0].label[0] == label);
  CHECK(refit[0].target == static_cast<int>(est.objects.size()));
  CHECK(refit[0].hidden == 1);
  const PolygonView h = refit[0].polygon(refit[0].object_count() - 1);
  for (size_t k = 0; k < 4; ++k) CHECK(h.v[k].x == far_fp[k].x);
}

TEST_CASE("belief particles: topped up to the sample count, kept in the state", "[belief]") {
  PolicyOptions po;
  po.belief.particles = true;
  int carried = 0, decisions = 0;
  for (int k : {0, 3}) {
    BenchConfig cfg;
    const Scene scene = generate_bench_scene(cfg, 8, bench_scene_seed(cfg.seed, 8, k));
    Env env;
    env.reset(scene, 0);
    OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
    const std::unique_ptr<Policy> p = make_policy("belief", perception, po);
    // a second policy restored from the first's state before every decision (laxray plan)
    const std::unique_ptr<Policy> q = make_policy("belief", perception, po);
    for (int t = 0; t < 4 && !env.done(); ++t) {
      const Observation obs = env.observe();
      q->restore_state(policy_state_from_json(policy_state_to_json(p->save_state()), "s"), "s");
      const Decision d = p->decide(obs);
      const Decision e = q->decide(obs);
      REQUIRE(d.has_action == e.has_action);
      if (!d.has_action) break;
      CHECK(d.action.label == e.action.label);
      CHECK(d.action.distance == e.action.distance);
      CHECK(d.score == e.score);
      CHECK(p->save_state() == q->save_state());
      // the count: survivors, then today's draws from there on (all K where they have room)
      const PolicyState s = p->save_state();
      REQUIRE(s.count("belief_particles") == 1);
      const std::vector<BeliefSample> particles =
          particles_from_numbers(s.at("belief_particles"), "s");
      SceneEstimate est = estimate_objects(obs);
      clip_depths(est);
      const Occupancy occ = perception.predict(obs);
      std::vector<double> w(occ.consistent.size());
      for (size_t i = 0; i < w.size(); ++i) w[i] = occ.consistent[i];
      const size_t fresh = sample_shelves(obs, est, *shared_cache(), w, po.belief).size();
      if (fresh == static_cast<size_t>(po.belief.samples)) CHECK(particles.size() == fresh);
      CHECK(particles_to_numbers(particles) == s.at("belief_particles"));
      // a particle carried from the last decision keeps its hidden objects' exact positions
      carried += t > 0 && s.at("belief_particles") != particles_to_numbers(sample_shelves(
                                                          obs, est, *shared_cache(), w, po.belief));
      ++decisions;
      env.step(d.action);
    }
    p->reset();
    CHECK(p->save_state().count("belief_particles") == 0);
  }
  CHECK(decisions >= 4);
  CHECK(carried > 0);  // some decision planned on carried particles, not today's draws
  // a malformed state is refused, naming the key
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  const std::unique_ptr<Policy> p = make_policy("belief", perception, po);
  PolicyState bad = p->save_state();
  bad["belief_particles"] = {1, 2};
  bad["belief_particle_push"] = {3, -1, 0.02};
  CHECK_THROWS_WITH(p->restore_state(bad, "s"), Catch::Contains("belief_particles"));
  bad.erase("belief_particle_push");
  CHECK_THROWS_WITH(p->restore_state(bad, "s"), Catch::Contains("belief_particle_push"));
  // particles restored into a policy that does not carry them
  PolicyOptions without = po;
  without.belief.particles = false;
  const std::unique_ptr<Policy> off = make_policy("belief", perception, without);
  PolicyState with = p->save_state();
  with["belief_particles"] = {0};
  with["belief_particle_push"] = {3, -1, 0.02};
  p->restore_state(with, "s");
  CHECK_THROWS_WITH(off->restore_state(with, "s"), Catch::Contains("belief.particles is off"));
}

TEST_CASE("belief particles: rollouts do not depend on the thread count", "[belief]") {
  BenchConfig c;
  c.policies = {"belief"};
  c.policy.belief.particles = true;
  c.occluders = {4, 8};
  c.scenes = 3;
  c.seed = 11;
  BenchRunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const BenchResult a = run_bench(c, one), b = run_bench(c, two);
  REQUIRE(a.rollouts.size() == 6);
  CHECK(bench_result_json(a.config, a.rollouts, Json(), true).dump() ==
        bench_result_json(b.config, b.rollouts, Json(), true).dump());
  CHECK(bench_config_to_json(a.config)["belief"]["particles"] == true);
}
