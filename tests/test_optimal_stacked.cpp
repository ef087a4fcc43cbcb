// The optimum with pick-and-place on stacked scenes (privileged/optimal_stacked.cpp).
#include <catch2/catch.hpp>

#include "hand_scenes.hpp"
#include "laxray/bench/optimal_rollout.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/pick_place.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/privileged/optimal.hpp"

using namespace laxray;
using laxray::test::Builder;

namespace {

// the stacked protocol's camera (the generator's stacked_camera_* defaults)
Camera stacked_camera() {
  Camera c;
  c.position = {0.0, 0.34, -0.45};
  c.pitch_deg = 20;
  return c;
}

// A low base spanning the shelf's width (x in [-0.23, 0.23], 0.02 m tall: lateral pushes move it
// at most 2 cm before a wall stops it), a 0.42 m wide, 0.12 m tall box on it (z in [0.225,
// 0.275], its top at 0.14 m), and the target centred behind them (x in [-0.035, 0.035], z in
// [0.415, 0.485]). Pushed with its base and along it, the box stays within 4 cm of the centre, so
// it still covers the target's x range, and from the camera (y 0.34, z -0.45) every ray to the
// target's top passes below the box's top (0.131 m at its back face): no push reveals. The
// floor places at the front, origin z 0.025 or 0.075 on the grid, put the box where every ray to
// the target passes above it (0.124 m at z = 0.10 to the target's lowest front edge): one
// pick-and-place reveals all of it.
Builder wall_to_wall_scene() {
  Builder b;
  b.scene.model.camera = stacked_camera();
  b.add(ObjectKind::kCuboid, box_footprint(0.46, 0.10), 0.0, 0.25, 0.02);
  b.on(0, ObjectKind::kCuboid, box_footprint(0.42, 0.05), 0.0, 0.25, 0.12);
  b.target(0.0, 0.45);
  validate_scene(b.scene);
  return b;
}

double visible_after(const Scene& scene, const std::vector<OptimalPush>& plan) {
  SceneState s = scene.state;
  for (const OptimalPush& p : plan) {
    Renderer r(scene.model);
    r.set_state(s);
    Frame f;
    r.render(f);
    const Observation obs = make_observation(scene.model, f);
    if (p.kind == ActionKind::kPush) {
      push_lateral(scene.model, s, p.object, p.action.distance);
    } else {
      REQUIRE(
          pick_and_place(scene.model, s, p.object, {p.pick_place.dx, p.pick_place.dz}, p.onto, obs)
              .outcome == PickPlaceResult::Outcome::kPlaced);
    }
    validate_scene({scene.model, s});
  }
  Renderer r(scene.model);
  r.set_state(s);
  Frame f;
  r.render(f);
  return target_visible_fraction(scene.model, s, f);
}

}  // namespace

TEST_CASE("the stacked optimum needs one pick-and-place where no push reveals", "[optimal]") {
  const Builder b = wall_to_wall_scene();
  const double start = visible_after(b.scene, {});
  CHECK(start < 0.9);
  // pushes only (the flat search's action set, on the stacked state): no plan of 3 pushes
  OptimalOptions pushes_only;
  pushes_only.pick_place = false;
  const OptimalResult p = plan_optimal(b.scene, 3, 0.9, pushes_only);
  CHECK(p.status == OptimalStatus::kUnsolvable);
  // with pick-and-places: one, the box lifted off the base
  const OptimalResult r = plan_optimal(b.scene, 3, 0.9);
  REQUIRE(r.status == OptimalStatus::kSolved);
  REQUIRE(r.plan.size() == 1);
  CHECK(r.plan[0].kind == ActionKind::kPickPlace);
  CHECK(r.plan[0].object == 1);
  CHECK(r.plan[0].onto == -1);  // to the floor in front
  // to a front grid row: z 0.025 or 0.075 keeps the box under every ray to the target (its back
  // top edge at z 0.10 m, 0.12 m high, under the 0.124 m of the lowest ray there)
  CHECK(r.plan[0].pick_place.dz + 0.25 <= 0.075 + 1e-12);
  CHECK(r.final_visible_fraction >= 0.9);
  CHECK(visible_after(b.scene, r.plan) >= 0.9);
  // and as the bench runs it: a rollout of one successful step
  RolloutConfig c;
  c.max_actions = 3;
  c.reveal = 0.9;
  const RolloutResult roll = run_optimal_rollout(b.scene, c, OptimalOptions{});
  CHECK(roll.success);
  CHECK(roll.steps.size() == 1);
}

TEST_CASE("the stacked optimum's pick-and-places are all executed by the engine", "[optimal]") {
  const Builder b = wall_to_wall_scene();
  Renderer r(b.scene.model);
  r.set_state(b.scene.state);
  Frame f;
  r.render(f);
  const Observation obs = make_observation(b.scene.model, f);
  const std::vector<OptimalPush> pp = optimal_pick_places(b.scene.model, b.scene.state, obs, {});
  REQUIRE_FALSE(pp.empty());
  for (const OptimalPush& p : pp) {
    CHECK(p.kind == ActionKind::kPickPlace);
    CHECK(p.object == 1);  // the base is covered, the target never picked
    SceneState s = b.scene.state;
    CHECK(
        pick_and_place(b.scene.model, s, p.object, {p.pick_place.dx, p.pick_place.dz}, p.onto, obs)
            .outcome == PickPlaceResult::Outcome::kPlaced);
    CHECK(s.x[2] == b.scene.state.x[2]);  // the target never moves
    CHECK(s.z[2] == b.scene.state.z[2]);
  }
}

TEST_CASE("the stacked optimum on generated stacked scenes: plans replay and keep stacks valid",
          "[optimal]") {
  GeneratorConfig g;
  g.stacked = true;
  g.occluders = 8;
  OptimalOptions o;
  o.stacked_max_states = 300;
  int solved = 0;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const Scene scene = generate_scene(g, seed);
    const OptimalResult r = plan_optimal(scene, 10, 0.9, o);
    if (r.status == OptimalStatus::kSolved || r.status == OptimalStatus::kBound) {
      ++solved;
      CHECK(visible_after(scene, r.plan) >= 0.9);
    }
    CHECK(r.states <= o.stacked_max_states + 20L * 1000);
  }
  CHECK(solved >= 1);
}
