// The suction tool's checks on a small stacked scene seen by the stacked protocol's camera
// (above the stacks, pitched down 20 degrees): the swept volume and its seen-free test (what a
// policy runs per candidate pick-and-place), and the whole pick_and_place on the true state.
#include <benchmark/benchmark.h>

#include <vector>

#include "laxray/base/suction.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/pick_place.hpp"
#include "laxray/engine/renderer.hpp"

namespace {

// a 0.20 x 0.10 base box with a 0.08 cube on it, a 0.20 tall box hiding the target behind it
struct Stacked {
  laxray::Scene scene;
  laxray::Observation obs;
  Stacked() {
    using laxray::box_footprint;
    using laxray::ObjectKind;
    laxray::SceneModel& m = scene.model;
    m.camera.position = {0.0, 0.34, -0.45};
    m.camera.pitch_deg = 20;
    auto add = [&](ObjectKind kind, double sx, double sz, double x, double z, double h, int on) {
      m.add_object(kind, box_footprint(sx, sz), h, {100, 100, 100});
      scene.state.x.push_back(x);
      scene.state.z.push_back(z);
      scene.state.yaw.push_back(0);
      scene.state.support.push_back(on);
    };
    add(ObjectKind::kCuboid, 0.20, 0.10, -0.10, 0.15, 0.10, -1);
    add(ObjectKind::kCuboid, 0.08, 0.08, -0.10, 0.15, 0.08, 0);
    add(ObjectKind::kCuboid, 0.14, 0.06, 0.15, 0.36, 0.20, -1);
    add(ObjectKind::kTarget, 0.07, 0.07, 0.15, 0.45, 0.07, -1);
    m.target = 3;
    laxray::validate_scene(scene);
    laxray::Renderer r(m);
    r.set_state(scene.state);
    laxray::Frame f;
    r.render(f);
    obs = laxray::make_observation(m, f);
  }
};

const Stacked& stacked() {
  static const Stacked s;
  return s;
}

// the destack of the cube to the floor in front: swept volume + seen-free test
void BM_SeenFreeDestack(benchmark::State& state) {
  const Stacked& s = stacked();
  bool free = false;
  for (auto _ : state) {
    const std::vector<laxray::SweptPiece> sweep =
        laxray::true_pick_place_sweep(s.scene.model, s.scene.state, 1, {0.16, -0.05}, -1);
    free = laxray::seen_free(s.obs, sweep);
    benchmark::DoNotOptimize(free);
  }
  state.counters["seen_free"] = free;
}
BENCHMARK(BM_SeenFreeDestack)->Unit(benchmark::kMicrosecond);

// the whole pick-and-place on a copy of the true state (every check, then the move)
void BM_PickAndPlaceDestack(benchmark::State& state) {
  const Stacked& s = stacked();
  for (auto _ : state) {
    laxray::SceneState st = s.scene.state;
    const laxray::PickPlaceResult r =
        laxray::pick_and_place(s.scene.model, st, 1, {0.16, -0.05}, -1, s.obs);
    benchmark::DoNotOptimize(r.outcome);
  }
}
BENCHMARK(BM_PickAndPlaceDestack)->Unit(benchmark::kMicrosecond);

}  // namespace
