// The suction tool's pick-and-place on the engine (docs/stacked.md, "Suction pick-and-place"):
// hand-computed moves on stacked scenes (destack to the floor, restack on top), each failure in
// its order (something on top, not seen free, the landing, the swept volume meeting an object)
// with nothing moved, Env's refusals, BatchEnv stepping pick-and-places as Env does, the
// incremental render after a pick-and-place, scripted rollouts' traces across threads, the
// filmstrip's and the rollout browser's pictures of picks and places, random moves keeping
// stacks valid, and sensor noise. The swept volume and the seen-free test alone:
// test_suction_sweep.cpp.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/base/suction.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/engine/batch_env.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/env_privileged.hpp"
#include "laxray/engine/env_snapshot.hpp"
#include "laxray/engine/pick_place.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/tools/filmstrip.hpp"
#include "laxray/tools/report.hpp"
#include "tests/suction_scenes.hpp"

using namespace laxray;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using laxray::test::Builder;
using laxray::test::label_of;
using laxray::test::stacked_scene;
using Outcome = PickPlaceResult::Outcome;

namespace {

// an observation that saw the whole empty shelf free: isolates the checks after seen-free
Observation empty_shelf_observation(const SceneModel& m) {
  Observation o;
  o.camera = m.camera;
  o.depth = empty_shelf_depth(m.camera, m.shelf);
  return o;
}

bool same_frames(const Frame& f, const Frame& g) {
  return f.depth.size() == g.depth.size() &&
         std::memcmp(f.depth.data(), g.depth.data(), f.depth.size() * sizeof(float)) == 0 &&
         f.seg == g.seg;
}

// the frame of a full render of the env's state
bool frame_is_full_render(const Env& env) {
  Renderer r(env.view_model());
  r.set_state(env_state(env));
  Frame f;
  r.render(f);
  return same_frames(f, env.frame());
}

std::string refusal(Env& env, const PickPlaceAction& a) {
  try {
    env.step(a);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("destack to the floor and restack on top, hand-computed", "[suction]") {
  Builder b = stacked_scene();
  Env env;
  env.reset(b.scene, 1);
  REQUIRE_FALSE(env.done());
  env.observe();
  // the cube from the base box's top to the floor at (0.06, 0.10)
  const EnvStep a = env.step(PickPlaceAction{label_of(1), 0.16, -0.05, kNoObject});
  CHECK(a.kind == ActionKind::kPickPlace);
  CHECK(a.outcome == Outcome::kPlaced);
  CHECK(a.reason.empty());
  CHECK(a.object == 1);
  CHECK(a.support == -1);
  CHECK(a.carried == 1);
  const SceneState& s = env_state(env);
  CHECK(s.x[1] == -0.10 + 0.16);
  CHECK(s.z[1] == 0.15 + -0.05);
  CHECK(s.yaw[1] == 0.0);
  CHECK(support_of(s, 1) == -1);
  CHECK(base_height(b.scene.model, s, 1) == 0.0);
  // nothing else moved
  for (int i : {0, 2, 3}) {
    CHECK(s.x[static_cast<size_t>(i)] == b.scene.state.x[static_cast<size_t>(i)]);
    CHECK(s.z[static_cast<size_t>(i)] == b.scene.state.z[static_cast<size_t>(i)]);
  }
  validate_scene({b.scene.model, s});
  CHECK(frame_is_full_render(env));

  // and back: onto the base box's top face, at its right end
  env.observe();
  const EnvStep c = env.step(PickPlaceAction{label_of(1), -0.10, 0.05, label_of(0)});
  CHECK(c.outcome == Outcome::kPlaced);
  CHECK(c.support == 0);
  CHECK(s.x[1] == (-0.10 + 0.16) + -0.10);
  CHECK(s.z[1] == (0.15 + -0.05) + 0.05);
  CHECK(support_of(s, 1) == 0);
  CHECK_THAT(base_height(b.scene.model, s, 1), WithinAbs(0.10, 1e-15));
  validate_scene({b.scene.model, s});
  CHECK(frame_is_full_render(env));
  CHECK(env.steps() == 2);
}

TEST_CASE("a pick-and-place fails, moving nothing, in the rule's order", "[suction]") {
  Builder b = stacked_scene();
  const SceneState start = b.scene.state;
  Env env;
  auto attempt = [&](const PickPlaceAction& a) {
    env.reset(b.scene, 1);
    env.observe();
    const EnvStep e = env.step(a);
    CHECK(env_state(env) == start);  // nothing moved
    CHECK(env.steps() == 1);         // the step counts
    CHECK(e.carried == 0);
    CHECK(frame_is_full_render(env));
    return e;
  };
  SECTION("something rests on the picked object") {
    const EnvStep e = attempt({label_of(0), 0.10, 0.0, kNoObject});
    CHECK(e.outcome == Outcome::kCovered);
    CHECK_THAT(e.reason, Contains("objects[1] rests on objects[0]"));
  }
  SECTION("a place behind an object is not seen free") {
    // on the floor behind the base box and its cube
    CHECK(attempt({label_of(1), 0.0, 0.15, kNoObject}).outcome == Outcome::kUnseen);
  }
  SECTION("a place on the hidden target is not seen free, and the target stays") {
    // behind the tall box, overlapping the target
    CHECK(attempt({label_of(1), 0.30, 0.35, kNoObject}).outcome == Outcome::kUnseen);
  }
  SECTION("a landing on a seen object's volume is not seen free") {
    // on the floor overlapping the base box
    CHECK(attempt({label_of(1), 0.0, -0.04, kNoObject}).outcome == Outcome::kUnseen);
  }
  SECTION("a landing within the blade thickness of a side wall") {
    // seen free, but its right edge at 0.245: less than the blade (0.01) from the wall
    const EnvStep e = attempt({label_of(1), 0.305, -0.05, kNoObject});
    CHECK(e.outcome == Outcome::kBlocked);
    CHECK_THAT(e.reason, Contains("walls"));
  }
  SECTION("a landing overhanging its new support") {
    // half of it past the base box's right end (x = 0): its top face does not hold it
    const EnvStep e = attempt({label_of(1), 0.10, 0.0, label_of(0)});
    CHECK(e.outcome == Outcome::kBlocked);
    CHECK_THAT(e.reason, Contains("not within the top face of objects[0]"));
  }
  SECTION("onto itself") {
    const EnvStep e = attempt({label_of(1), 0.0, 0.0, label_of(1)});
    CHECK(e.outcome == Outcome::kBlocked);
    CHECK_THAT(e.reason, Contains("itself"));
  }
}

TEST_CASE("the landing rule and the swept volume on the true geometry", "[suction]") {
  // behind the seen-free test: an observation of the empty shelf sees everything free
  Builder b = stacked_scene();
  const int tall = b.add(ObjectKind::kCuboid, box_footprint(0.04, 0.06), 0.03, 0.15, 0.35);
  validate_scene(b.scene);
  const SceneModel& m = b.scene.model;
  const Observation free_everywhere = empty_shelf_observation(m);
  auto run = [&](int object, Vec2 t, int support) {
    SceneState s = b.scene.state;
    const PickPlaceResult r = pick_and_place(m, s, object, t, support, free_everywhere);
    if (r.outcome != Outcome::kPlaced) CHECK(s == b.scene.state);
    return r;
  };
  SECTION("overlapping an object") {
    const PickPlaceResult r = run(1, {0.0, -0.04}, -1);  // into the base box
    CHECK(r.outcome == Outcome::kBlocked);
    CHECK_THAT(r.reason, Contains("overlaps objects[0]"));
  }
  SECTION("above the shelf") {
    // the tall box (0.35) onto the base box (top at 0.10)
    const PickPlaceResult r = run(tall, {-0.06, 0.0}, 0);
    CHECK(r.outcome == Outcome::kBlocked);
    CHECK_THAT(r.reason, Contains("above the shelf"));
  }
  SECTION("onto the target") {
    CHECK_THAT(run(1, {0.25, 0.30}, 3).reason, Contains("the target"));
  }
  SECTION("the band through a tall object") {
    // the cube from the base box to the floor at the right: its band (y in [0.31, 0.39]) passes
    // over the tall box (top 0.35)
    const PickPlaceResult r = run(1, {0.22, -0.05}, -1);
    CHECK(r.outcome == Outcome::kBlocked);
    CHECK_THAT(r.reason, Contains("swept volume meets objects[" + std::to_string(tall) + "]"));
    // the camera sees the tall box there: the rollout's check stops it first
    Env env;
    env.reset(b.scene, 1);
    env.observe();
    CHECK(env.step(PickPlaceAction{label_of(1), 0.22, -0.05, kNoObject}).outcome ==
          Outcome::kUnseen);
  }
  SECTION("and a free move") {
    SceneState s = b.scene.state;
    CHECK(pick_and_place(m, s, 1, {-0.0, -0.0}, 0, free_everywhere).outcome == Outcome::kPlaced);
    CHECK(s == b.scene.state);
  }
}

TEST_CASE("Env refuses malformed pick-and-places, one clear error each", "[suction]") {
  Builder b = stacked_scene();
  Env env;
  CHECK_THAT(refusal(env, {label_of(1), 0, 0, kNoObject}), Contains("before reset"));
  env.reset(b.scene, 1);
  CHECK_THAT(refusal(env, {label_of(1), 0, 0, kNoObject}), Contains("without an observe"));
  env.observe();
  CHECK_THAT(refusal(env, {label_of(1), std::nan(""), 0, kNoObject}),
             Contains("pick_place.dx must be finite"));
  CHECK_THAT(refusal(env, {label_of(1), 0, 1.0 / 0.0, kNoObject}),
             Contains("pick_place.dz must be finite"));
  CHECK_THAT(refusal(env, {kNoObject, 0, 0, kNoObject}), Contains("pick_place.label 0"));
  CHECK_THAT(refusal(env, {label_of(3), 0, 0, kNoObject}), Contains("names the target"));
  CHECK_THAT(refusal(env, {200, 0, 0, kNoObject}), Contains("pick_place.label 200 is not shown"));
  CHECK_THAT(refusal(env, {label_of(1), 0, 0, label_of(3)}),
             Contains("pick_place.onto names the target"));
  CHECK_THAT(refusal(env, {label_of(1), 0, 0, 201}), Contains("pick_place.onto 201 is not shown"));
  CHECK(env.steps() == 0);
  CHECK(env_state(env) == b.scene.state);
  // the tagged action reaches the same checks
  CHECK_THROWS_WITH(env.check_action(pick_place_action({kNoObject, 0, 0, kNoObject})),
                    Contains("pick_place.label 0"));
  EnvConfig spent;
  spent.max_actions = 1;
  Env one(spent);
  one.reset(b.scene, 1);
  one.observe();
  one.step(PickPlaceAction{label_of(0), 0, 0, kNoObject});  // covered: fails, but counts
  CHECK(one.done());
  CHECK_THAT(refusal(one, {label_of(1), 0, 0, kNoObject}), Contains("after done"));
}

TEST_CASE("BatchEnv steps pick-and-places and pushes as Env does, for any thread count",
          "[suction]") {
  const Scene scene = stacked_scene().scene;
  PushAction push;
  push.label = label_of(2);
  push.distance = -0.02;
  // env 0 destacks the cube, env 1 picks the covered base box, env 2 pushes the tall box
  const std::vector<Action> actions = {pick_place_action({label_of(1), 0.16, -0.05, kNoObject}),
                                       pick_place_action({label_of(0), 0.10, 0.0, kNoObject}),
                                       push_action(push)};
  const int n = static_cast<int>(actions.size());
  std::vector<SceneState> states[2];
  for (int threads : {1, 2}) {
    BatchEnv batch(n, EnvConfig{}, threads);
    for (int i = 0; i < n; ++i) batch.env(i).reset(scene, 1);
    std::vector<Observation> obs;
    batch.observe(obs);
    std::vector<int> object(3), carried(3);
    std::vector<double> visible(3), actual(3);
    std::vector<uint8_t> done(3);
    std::vector<int8_t> outcome(3);
    BatchStepOut out{object.data(),  actual.data(), carried.data(),
                     visible.data(), done.data(),   outcome.data()};
    // all or nothing: a malformed action in one env is refused before any env moves
    std::vector<Action> bad = actions;
    bad[1] = pick_place_action({label_of(3), 0, 0, kNoObject});
    CHECK_THROWS_WITH(batch.step(bad.data(), nullptr, out),
                      Contains("env 1: ") && Contains("names the target"));
    for (int i = 0; i < n; ++i) CHECK(env_state(batch.env(i)) == scene.state);
    batch.step(actions.data(), nullptr, out);
    CHECK(outcome == std::vector<int8_t>{static_cast<int8_t>(Outcome::kPlaced),
                                         static_cast<int8_t>(Outcome::kCovered), -1});
    for (int i = 0; i < n; ++i) {
      INFO("env " << i);
      Env one;
      one.reset(scene, 1);
      one.observe();
      const EnvStep s = one.step(actions[static_cast<size_t>(i)]);
      CHECK(object[static_cast<size_t>(i)] == s.object);
      CHECK(carried[static_cast<size_t>(i)] == s.carried);
      CHECK(actual[static_cast<size_t>(i)] == s.actual_distance);
      CHECK(visible[static_cast<size_t>(i)] == s.visible_fraction);
      CHECK(env_state(batch.env(i)) == env_state(one));
      states[threads - 1].push_back(env_state(batch.env(i)));
    }
  }
  CHECK(states[0] == states[1]);
}

namespace {

// a scripted searcher: at each step the first of its actions whose labels the observation shows
class Script : public Policy {
 public:
  explicit Script(std::vector<Action> actions) : actions_(std::move(actions)) {}
  std::string name() const override { return "script"; }
  void reset() override { next_ = 0; }
  Decision decide(const Observation& obs) override {
    auto shown = [&](uint8_t l) {
      return l == kNoObject || std::memchr(obs.labels.data(), l, obs.labels.size()) != nullptr;
    };
    Decision d;
    while (next_ < actions_.size()) {
      const Action& a = actions_[next_++];
      const bool ok = a.kind == ActionKind::kPush
                          ? shown(a.push.label)
                          : shown(a.pick_place.label) && shown(a.pick_place.onto);
      if (!ok) continue;
      d.has_action = true;
      d.kind = a.kind;
      d.action = a.push;
      d.pick_place = a.pick_place;
      break;
    }
    return d;
  }

 private:
  std::vector<Action> actions_;
  size_t next_ = 0;
};

std::vector<Action> script_actions() {
  PushAction push;
  push.label = label_of(2);
  push.distance = -0.02;
  return {pick_place_action({label_of(0), 0.1, 0, kNoObject}),       // covered
          pick_place_action({label_of(1), 0.16, -0.05, kNoObject}),  // destack
          pick_place_action({label_of(1), 0.30, 0.35, kNoObject}),   // unseen
          push_action(push),
          pick_place_action({label_of(1), -0.10, 0.05, label_of(0)}),  // restack
          pick_place_action({label_of(1), 0.10, 0.0, label_of(0)})};   // overhangs
}

}  // namespace

TEST_CASE("scripted pick-and-place rollouts: traces, frames, threads", "[suction]") {
  const Scene scene = stacked_scene().scene;
  RolloutConfig config;
  auto rollout = [&]() {
    Script script(script_actions());
    return run_rollout(scene, script, config);
  };
  const RolloutResult r = rollout();
  REQUIRE(r.steps.size() == 6);
  const Json j = rollout_to_json(r, true);
  const Json& a = j["actions"];
  CHECK(a[0]["kind"] == "pick_place");
  CHECK(a[0]["outcome"] == "covered");
  CHECK(a[1]["outcome"] == "placed");
  CHECK(a[1]["support"] == -1);
  CHECK(a[1]["objects_moved"] == 1);
  CHECK(a[2]["outcome"] == "unseen");
  CHECK_FALSE(a[3].contains("kind"));  // a push's record is the flat world's
  CHECK(a[3].contains("blade_side"));
  CHECK(a[4]["outcome"] == "placed");
  CHECK(a[4]["support"] == 0);
  CHECK(a[4]["onto"] == label_of(0));
  CHECK(a[5]["outcome"] == "blocked");
  CHECK(a[5]["reason"].get<std::string>().find("top face") != std::string::npos);
  // the failures are counted as steps only where futile actions are
  StepCounting counting;
  CHECK(counted_steps(r, counting) == 6);
  counting.futile_pushes = false;
  CHECK(counted_steps(r, counting) == 2 + (std::abs(r.steps[3].actual_distance) > 0 ? 1 : 0));

  // the incremental render equals a full render after each step
  RolloutConfig full = config;
  EnvConfig ec = rollout_env_config(full);
  ec.incremental_render = false;
  Env inc, ref(ec);
  inc.reset(scene, 0);
  ref.reset(scene, 0);
  Script s1(script_actions()), s2(script_actions());
  while (!inc.done()) {
    const Observation o = inc.observe();
    const Observation p = ref.observe();
    REQUIRE(o.labels == p.labels);
    REQUIRE(std::memcmp(o.depth.data(), p.depth.data(), o.depth.size() * sizeof(float)) == 0);
    const Decision d = s1.decide(o);
    s2.decide(p);
    if (!d.has_action) break;
    const EnvStep x = inc.step(d.chosen()), y = ref.step(d.chosen());
    CHECK(x.outcome == y.outcome);
    CHECK(x.visible_fraction == y.visible_fraction);
    CHECK(frame_is_full_render(inc));
  }

  // the same traces on four threads at once
  const std::string hash = trace_hash(r);
  std::vector<std::string> hashes(4);
  std::vector<std::thread> threads;
  for (size_t t = 0; t < hashes.size(); ++t)
    threads.emplace_back([&, t] { hashes[t] = trace_hash(rollout()); });
  for (std::thread& t : threads) t.join();
  for (const std::string& h : hashes) CHECK(h == hash);
}

namespace {

// pixels of exactly `color` in the colour part (the top camera-sized rows) of a filmstrip column
int pixels_of(const Image8& image, int rows, Rgb color) {
  int n = 0;
  for (int v = 0; v < rows; ++v)
    for (int u = 0; u < image.width; ++u) {
      const size_t p = 3 * (static_cast<size_t>(v) * image.width + u);
      n += image.data[p] == color[0] && image.data[p + 1] == color[1] &&
           image.data[p + 2] == color[2];
    }
  return n;
}

}  // namespace

TEST_CASE("the filmstrip and the rollout browser show picks and places", "[suction]") {
  const Scene scene = stacked_scene().scene;
  RolloutConfig config;
  config.keep_frames = true;
  Script script(script_actions());
  const RolloutResult r = run_rollout(scene, script, config);
  REQUIRE(r.frames.size() == r.steps.size() + 2);  // and the no-action decision, the final view
  // the frames know where the object goes and how it ended
  const StepFrame& destack = r.frames[1];
  CHECK(destack.kind == ActionKind::kPickPlace);
  CHECK(destack.outcome == "placed");
  REQUIRE(destack.pick_footprint.size() == 4);
  CHECK(destack.place_footprint[0].x == destack.pick_footprint[0].x + 0.16);
  CHECK_THAT(destack.pick_top, WithinAbs(0.18, 1e-15));
  CHECK_THAT(destack.place_top, WithinAbs(0.08, 1e-15));
  CHECK(r.frames[0].outcome == "covered");
  // the picture: the pick outlined in orange, the place in cyan (red for a failure), drawn over
  // the colour image that has neither
  const int H = scene.model.camera.height;
  const Rgb orange{255, 150, 30}, cyan{40, 230, 255}, red{255, 40, 40};
  StepFrame bare = destack;
  bare.has_action = false;
  const Image8 none = filmstrip_column(scene.model.camera, bare);
  const Image8 placed = filmstrip_column(scene.model.camera, destack);
  const Image8 covered = filmstrip_column(scene.model.camera, r.frames[0]);
  CHECK(pixels_of(placed, H, orange) > pixels_of(none, H, orange) + 20);
  CHECK(pixels_of(placed, H, cyan) > pixels_of(none, H, cyan) + 20);
  CHECK(pixels_of(covered, H, red) > pixels_of(none, H, red) + 20);
  // the browser's frames: the kind, the outcome and where it went
  RolloutRecord record;
  record.policy = r.policy;
  const Json page = report_rollout_json(record, r, "strip.png");
  const Json& frames = page["frames"];
  CHECK(frames[0]["kind"] == "pick_place");
  CHECK(frames[0]["outcome"] == "covered");
  CHECK(frames[1]["outcome"] == "placed");
  CHECK(frames[1]["support"] == -1);
  CHECK(frames[3]["kind"] == "push");
  CHECK(frames[4]["support"] == 0);
}

TEST_CASE("random pick-and-places keep every stack stable and nothing overlapping", "[suction]") {
  // the landing rule and the swept-volume check alone (an observation that saw everything free):
  // whatever they let through must leave a valid scene, and the target where it was
  Builder b = stacked_scene();
  b.on(2, ObjectKind::kCuboid, box_footprint(0.06, 0.04), 0.12, 0.36, 0.05);  // on the tall box
  b.add(ObjectKind::kCylinder, regular_polygon_footprint(0.03, 12), -0.18, 0.45, 0.12);
  validate_scene(b.scene);
  const SceneModel& m = b.scene.model;
  const Observation free_everywhere = empty_shelf_observation(m);
  const size_t n = m.object_count();
  Rng rng(20261223);
  SceneState s = b.scene.state;
  int placed = 0, restacked = 0;
  for (int k = 0; k < 600; ++k) {
    int object = static_cast<int>(rng.uniform_int(0, static_cast<int64_t>(n) - 1));
    if (object == m.target) continue;
    const int onto = static_cast<int>(rng.uniform_int(-1, static_cast<int64_t>(n) - 1));
    // a restack aims near the support's centre (a uniform draw rarely fits its top face)
    Vec2 t{rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)};
    if (onto >= 0)
      t = {s.x[static_cast<size_t>(onto)] - s.x[static_cast<size_t>(object)] +
               rng.uniform(-0.03, 0.03),
           s.z[static_cast<size_t>(onto)] - s.z[static_cast<size_t>(object)] +
               rng.uniform(-0.03, 0.03)};
    const SceneState before = s;
    const PickPlaceResult r = pick_and_place(m, s, object, t, onto, free_everywhere);
    if (r.outcome != Outcome::kPlaced) {
      CHECK(s == before);
      continue;
    }
    ++placed;
    restacked += onto >= 0;
    INFO("step " << k << ": objects[" << object << "] onto " << onto);
    REQUIRE_NOTHROW(validate_scene({m, s}));
    CHECK(support_of(s, static_cast<size_t>(object)) == onto);
    const size_t target = static_cast<size_t>(m.target);
    CHECK((s.x[target] == before.x[target] && s.z[target] == before.z[target]));
  }
  // the draws reached both kinds of landing
  CHECK(placed > 10);
  CHECK(restacked > 5);
}

TEST_CASE("a pick-and-place under sensor noise: the noisy depth, snapshots, full renders",
          "[suction]") {
  // depth noise and dropped pixels: the swept volume meets pixels seen nearer than the floor
  // by more than 1 mm, or not at all, so the destack is unseen; camera jitter alone: the rays
  // are the true camera's, the frame's, so it is placed
  EnvConfig c;
  Outcome expected = Outcome::kUnseen;
  SECTION("depth noise and dropouts") {
    c.noise.depth_sigma_base = 0.002;
    c.noise.dropout_probability = 0.01;
  }
  SECTION("camera jitter") {
    c.noise.camera_position_sigma = 0.002;
    c.noise.camera_angle_sigma_deg = 0.2;
    expected = Outcome::kPlaced;
  }
  EnvConfig full = c;
  full.incremental_render = false;
  const Scene scene = stacked_scene().scene;
  Env a(c), ref(full);
  a.reset(scene, 5);
  ref.reset(scene, 5);
  a.observe();
  ref.observe();
  const EnvSnapshot saved = save_env_snapshot(a);
  const PickPlaceAction destack{label_of(1), 0.16, -0.05, kNoObject};
  const EnvStep x = a.step(destack), y = ref.step(destack);
  CHECK(x.outcome == expected);
  CHECK(y.outcome == expected);
  CHECK(env_state(a) == env_state(ref));
  CHECK(a.visible_fraction() == ref.visible_fraction());
  CHECK(same_frames(a.frame(), ref.frame()));
  // a restored snapshot steps the same
  Env b(c);
  restore_env_snapshot(b, saved);
  const EnvStep z = b.step(destack);
  CHECK(z.outcome == x.outcome);
  CHECK(env_state(b) == env_state(a));
}
