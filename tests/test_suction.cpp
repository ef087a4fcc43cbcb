// The suction tool's pick-and-place (docs/stacked.md, "Suction pick-and-place"): its swept
// volume and the seen-free test, hand-computed moves on stacked scenes (destack to the floor,
// restack on top), each failure in its order (something on top, not seen free, the landing,
// the swept volume meeting an object) with nothing moved, Env's refusals, the incremental render
// after a pick-and-place, scripted rollouts' traces across threads, and the filmstrip's and the
// rollout browser's pictures of picks and places.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hand_scenes.hpp"
#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/base/suction.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/env_privileged.hpp"
#include "laxray/engine/env_snapshot.hpp"
#include "laxray/engine/pick_place.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/tools/filmstrip.hpp"
#include "laxray/tools/report.hpp"

using namespace laxray;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using laxray::test::Builder;
using Outcome = PickPlaceResult::Outcome;

namespace {

// the stacked protocol's camera: above the stacks, looking down into the shelf
Camera stacked_camera() {
  Camera c;
  c.position = {0.0, 0.34, -0.45};
  c.pitch_deg = 20;
  return c;
}

// objects 0: a 0.20 x 0.10 base box (top at 0.10), 1: a 0.08 cube on it, 2: a 0.20 tall box at
// the back right hiding 3: the target behind it
Builder stacked_scene() {
  Builder b;
  b.scene.model.camera = stacked_camera();
  b.box(-0.20, 0.00, 0.15, 0.10);
  b.on(0, ObjectKind::kCuboid, box_footprint(0.08, 0.08), -0.10, 0.15, 0.08);
  b.add(ObjectKind::kCuboid, box_footprint(0.14, 0.06), 0.15, 0.36, 0.20);
  b.target(0.15, 0.45);
  validate_scene(b.scene);
  return b;
}

uint8_t label_of(int object) {
  return seg_id_of_object(object);
}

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

TEST_CASE("a ray's span through a prism", "[suction]") {
  const std::vector<Vec2> sq = box_footprint(0.2, 0.2);  // x, z in [-0.1, 0.1]
  const Prism p = make_prism({sq.data(), sq.size()}, 0.1, 0.05);
  const double o[3] = {0, 0.1, -1}, d[3] = {0, 0, 1};
  const RaySpan s = ray_prism_span(p, o, d);
  CHECK(s.hit());
  CHECK_THAT(s.t_in, WithinAbs(0.9, 1e-15));
  CHECK_THAT(s.t_out, WithinAbs(1.1, 1e-15));
  CHECK(s.t_in == ray_prism_entry(p, o, d));
  const double above[3] = {0, 0.2, -1};  // over the top face (y 0.15)
  CHECK_FALSE(ray_prism_span(p, above, d).hit());
  const double down[3] = {0, -1, 0}, top[3] = {0.05, 1.0, 0.0};  // straight down through caps
  const RaySpan v = ray_prism_span(p, top, down);
  CHECK_THAT(v.t_in, WithinAbs(0.85, 1e-15));
  CHECK_THAT(v.t_out, WithinAbs(0.95, 1e-15));
}

TEST_CASE("the convex hull helper", "[suction]") {
  const std::vector<Vec2> h =
      convex_hull({{0, 0}, {1, 0}, {0.5, 0.5}, {1, 1}, {0, 1}, {0.5, 0}, {0.2, 0.7}});
  REQUIRE(h.size() == 4);  // the interior and the collinear points dropped
  CHECK(polygon_is_convex_ccw({h.data(), h.size()}));
  CHECK(polygon_area({h.data(), h.size()}) == 1.0);
}

TEST_CASE("the swept volume of a pick-and-place, hand-computed", "[suction]") {
  // a 0.1 square at x in [0, 0.1], z in [0.2, 0.3], 0.1 tall on the floor, moved by (0.1, 0.1)
  // onto a support whose top is at 0.05; shelf height 0.4, blade 0.01: the band is
  // y in [0.29, 0.39]
  const std::vector<Vec2> fp = {{0, 0.2}, {0.1, 0.2}, {0.1, 0.3}, {0, 0.3}};
  Shelf shelf;
  shelf.height = 0.4;
  const std::vector<SweptPiece> s =
      pick_place_sweep({fp.data(), fp.size()}, 0.0, 0.1, {0.1, 0.1}, 0.05, shelf, 0.01);
  REQUIRE(s.size() == 3);
  // the lift column: over the pick, from its top (0.1) to the band's top (0.39)
  CHECK(s[0].footprint.size() == 4);
  CHECK(s[0].base == 0.1);
  CHECK_THAT(s[0].height, WithinAbs(0.29, 1e-15));
  // the band: the hull of both footprints and both slid to z = 0
  CHECK_THAT(s[1].base, WithinAbs(0.29, 1e-15));
  CHECK(s[1].height == 0.1);
  const std::vector<Vec2>& band = s[1].footprint;
  REQUIRE(band.size() == 5);
  CHECK(polygon_is_convex_ccw({band.data(), band.size()}));
  // (0, 0), (0.2, 0), (0.2, 0.4), (0.1, 0.4), (0, 0.3): area 0.08 - 0.005
  CHECK_THAT(polygon_area({band.data(), band.size()}), WithinAbs(0.075, 1e-15));
  const Box2 b = polygon_bounds({band.data(), band.size()});
  CHECK(b.min_z == 0.0);
  CHECK_THAT(b.max_x, WithinAbs(0.2, 1e-15));
  CHECK_THAT(b.max_z, WithinAbs(0.4, 1e-15));
  // the lowering column: over the place, from its new base to the band's top
  CHECK(s[2].base == 0.05);
  CHECK_THAT(s[2].height, WithinAbs(0.34, 1e-15));
  CHECK_THAT(s[2].footprint[0].x, WithinAbs(0.1, 1e-15));
  CHECK_THAT(s[2].footprint[0].z, WithinAbs(0.3, 1e-15));
}

TEST_CASE("seen_free: in front of the observed surface, seen, inside the image", "[suction]") {
  const Camera cam = stacked_camera();
  Observation o;
  o.camera = cam;
  o.depth = empty_shelf_depth(cam, Shelf{});
  const std::vector<Vec2> sq = box_footprint(0.1, 0.1);
  auto piece = [&](double x, double z, double base, double h) {
    SweptPiece p;
    for (const Vec2& v : sq) p.footprint.push_back({x + v.x, z + v.z});
    p.base = base;
    p.height = h;
    return std::vector<SweptPiece>{p};
  };
  // resting on the floor, inside the empty shelf: every ray ends at the floor or beyond
  CHECK(seen_free(o, piece(0, 0.3, 0, 0.1)));
  // through the floor: its exit is below the surface the camera saw
  CHECK_FALSE(seen_free(o, piece(0, 0.3, -0.01, 0.1)));
  // 0.2 mm into the floor: within the 1 mm tolerance along every ray (these rays fall at more
  // than 19 degrees, so 0.2 mm down is at most 0.6 mm of depth)
  CHECK(seen_free(o, piece(0, 0.3, -0.0002, 0.1)));
  // into the back wall
  CHECK_FALSE(seen_free(o, piece(0, 0.55, 0.1, 0.1)));
  // a pixel with no depth where the piece is
  Observation holes = o;
  const PinholeCamera pc(cam);
  const double centre[3] = {0, 0.05, 0.3};
  double u = 0, v = 0;
  REQUIRE(pc.project(centre, u, v));
  holes.depth[static_cast<size_t>(v) * cam.width + static_cast<size_t>(u)] = 0;
  CHECK_FALSE(seen_free(holes, piece(0, 0.3, 0, 0.1)));
  // outside the image: behind the camera, or beside the view
  CHECK_FALSE(seen_free(o, piece(0, -0.6, 0, 0.1)));
  CHECK_FALSE(seen_free(o, piece(1.0, 0.3, 0, 0.1)));
}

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

TEST_CASE("the picked object's own body is free space for its own move", "[suction]") {
  // the swept volume may pass through the object's own body where the observation shows that
  // body (the tool carries it away): an object taller than half the band's top, whose band
  // reaches into its own body, can be picked, and a place its current body covers can be used
  auto moved_forward = [](double height) {
    Builder b;
    b.scene.model.camera = stacked_camera();
    b.add(ObjectKind::kCuboid, box_footprint(0.06, 0.06), -0.15, 0.30, height);
    b.add(ObjectKind::kCuboid, box_footprint(0.14, 0.06), 0.15, 0.36, 0.20);
    b.target(0.15, 0.45);
    Env env;
    env.reset(b.scene, 1);
    env.observe();
    // 22 cm towards the opening, on the floor, nothing in the way
    return env.step(PickPlaceAction{label_of(0), 0.0, -0.22, kNoObject}).outcome;
  };
  // 0.18 m: the band is y in [0.21, 0.39], above its top
  CHECK(moved_forward(0.18) == Outcome::kPlaced);
  // 0.25 m: the band is y in [0.14, 0.39], inside its own seen body up to 0.25
  CHECK(moved_forward(0.25) == Outcome::kPlaced);
  // the stacked cube set down 2 cm to the right on its support: the place its old body covers
  // is its own; 12 cm away on the floor, clear of it: placed
  Builder s = stacked_scene();
  Env env;
  env.reset(s.scene, 1);
  env.observe();
  CHECK(env.step(PickPlaceAction{label_of(1), 0.02, 0.0, label_of(0)}).outcome == Outcome::kPlaced);
  env.observe();
  CHECK(env.step(PickPlaceAction{label_of(1), 0.14, -0.05, kNoObject}).outcome == Outcome::kPlaced);
}

TEST_CASE("the own body's exemption stops at the body: behind it stays unseen", "[suction]") {
  // with the exemption a piece may reach the body's far side, never past it: a 0.25 m box
  // moved 10 cm straight back lands in the space its body hides, which stays unseen
  Builder b;
  b.scene.model.camera = stacked_camera();
  b.add(ObjectKind::kCuboid, box_footprint(0.06, 0.06), -0.15, 0.20, 0.25);
  b.add(ObjectKind::kCuboid, box_footprint(0.14, 0.06), 0.15, 0.36, 0.20);  // hides the target
  b.target(0.15, 0.45);
  Env env;
  env.reset(b.scene, 1);
  env.observe();
  CHECK(env.step(PickPlaceAction{label_of(0), 0.0, 0.10, kNoObject}).outcome == Outcome::kUnseen);
}
