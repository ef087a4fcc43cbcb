// Pushes with stacks: a pushed object carries its stack, collisions only between objects whose
// height ranges overlap, an object sliding on its support stops at the support's edge, the
// blade's slot at the pushed object's level; hand-computed cases, invariants after random pushes
// on random stacked scenes, and the flat world's results bit for bit through the stacked code.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <vector>

#include "hand_scenes.hpp"
#include "laxray/base/error.hpp"
#include "laxray/base/push_chain.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/engine/scene.hpp"
#include "laxray/privileged/optimal.hpp"

using namespace laxray;
using Catch::Matchers::WithinAbs;
using laxray::test::Builder;

namespace {

// contacts stop 1e-9 short of touching; hand-computed positions agree to this
constexpr double kEps = 1e-8;

bool contains(const std::vector<int>& v, int i) {
  return std::find(v.begin(), v.end(), i) != v.end();
}

// A raw polygon set for push_chain itself: squares (side 0.04) at depth 0.2 with explicit base
// heights, heights and supports (push_chain takes the levels as given)
struct RawPolygons {
  std::vector<Vec2> world;
  std::vector<uint32_t> offset, count;
  std::vector<double> x, z, base, height;
  std::vector<int32_t> support;
  int add(double cx, double cz, double b, double h, int32_t s = -1, double side = 0.04) {
    offset.push_back(static_cast<uint32_t>(world.size()));
    for (const Vec2& p : box_footprint(side, side)) world.push_back({cx + p.x, cz + p.z});
    count.push_back(4);
    x.push_back(cx);
    z.push_back(cz);
    base.push_back(b);
    height.push_back(h);
    support.push_back(s);
    return static_cast<int>(x.size()) - 1;
  }
  ChainPolygons view() {
    ChainPolygons p{&world, offset.data(), count.data(), static_cast<int>(x.size())};
    p.base = base.data();
    p.height = height.data();
    p.support = support.data();
    return p;
  }
};

const Box2 kInside = shelf_interior(Shelf{});

}  // namespace

// a base box (x in [-0.20, 0], 0.10 tall) with a cube on it and a smaller cube on that: a push of
// the base moves all three by the same distance; a floor box pushed into the base from the right
// meets it and carries it with its whole stack to the left wall
TEST_CASE("stack push: the pushed object carries its stack, a met object joins with its stack",
          "[push][stacks]") {
  Builder b;
  const int base = b.box(-0.20, 0.00, 0.15, 0.10);
  const int mid = b.on(base, ObjectKind::kCuboid, box_footprint(0.08, 0.08), -0.10, 0.15, 0.08);
  const int top = b.on(mid, ObjectKind::kCuboid, box_footprint(0.04, 0.04), -0.10, 0.15, 0.05);
  const int pusher = b.box(0.05, 0.10, 0.15, 0.10);
  b.target(0.12, 0.40);
  validate_scene(b.scene);
  SceneState s = b.scene.state;

  SECTION("the base pushed") {
    const PushResult r = push_lateral(b.scene.model, s, base, 0.03);
    CHECK(r.stop == PushResult::Stop::kCompleted);
    CHECK(r.moved == 0.03);
    CHECK(r.carried == std::vector<int>{base, mid, top});
    for (int i : {base, mid, top}) CHECK_THAT(s.x[i], WithinAbs(-0.07, 1e-15));
    CHECK(s.x[pusher] == b.scene.state.x[pusher]);
    CHECK_NOTHROW(validate_scene({b.scene.model, s}));
  }
  SECTION("a floor box meets the base") {
    // 0.05 to contact, then the base's left face 0.05 from the wall
    const PushResult r = push_lateral(b.scene.model, s, pusher, -0.30);
    CHECK(r.stop == PushResult::Stop::kWall);
    CHECK_THAT(r.moved, WithinAbs(0.10, kEps));
    CHECK(r.carried == std::vector<int>{pusher, base, mid, top});
    CHECK_THAT(s.x[base], WithinAbs(-0.15, kEps));
    // the stack moved rigidly
    CHECK_THAT(s.x[mid] - s.x[base], WithinAbs(0.0, 1e-15));
    CHECK_THAT(s.x[top] - s.x[base], WithinAbs(0.0, 1e-15));
    CHECK_NOTHROW(validate_scene({b.scene.model, s}));
  }
}

// push_chain's level rule alone (levels given, supports the floor): a 0.05 tall square pushed
// right passes under one whose range starts at its top (touching, no positive overlap) and one
// far above, and meets one whose range overlaps its own by 0.01
TEST_CASE("stack push: collisions only between overlapping height ranges", "[push][stacks]") {
  RawPolygons p;
  const int mover = p.add(-0.15, 0.2, 0.0, 0.05);
  const int touching = p.add(-0.05, 0.2, 0.05, 0.05);
  const int above = p.add(0.02, 0.2, 0.20, 0.05);
  const int overlapping = p.add(0.10, 0.2, 0.04, 0.05);
  const ChainPolygons view = p.view();
  CHECK_FALSE(view.levels_overlap(mover, touching));
  CHECK_FALSE(view.levels_overlap(mover, above));
  CHECK(view.levels_overlap(mover, overlapping));
  // 0.21 to contact (right face -0.13 to 0.08), then 0.09 more carrying it
  const ChainPush r =
      push_chain(view, kInside, -1, false, mover, {1, 0}, 0.30, p.x.data(), p.z.data());
  CHECK(r.stop == ChainPush::Stop::kCompleted);
  CHECK_THAT(r.moved, WithinAbs(0.30, 1e-15));
  CHECK(r.carried == std::vector<int>{mover, overlapping});
  CHECK_THAT(p.x[mover], WithinAbs(0.15, 1e-15));
  CHECK_THAT(p.x[overlapping], WithinAbs(0.19, kEps));
  CHECK(p.x[touching] == -0.05);
  CHECK(p.x[above] == 0.02);
}

// a 0.08 cube on the base box (x in [-0.14, -0.06] on [-0.20, 0]) slides on it: 0.06 to the
// base's right edge, nothing else moves
TEST_CASE("stack push: an upper object slides to its support's edge", "[push][stacks]") {
  Builder b;
  const int base = b.box(-0.20, 0.00, 0.15, 0.10);
  const int cube = b.on(base, ObjectKind::kCuboid, box_footprint(0.08, 0.08), -0.10, 0.15, 0.08);
  b.target(0.12, 0.40);
  SceneState s = b.scene.state;
  PushResult r = push_lateral(b.scene.model, s, cube, 0.10);
  CHECK(r.stop == PushResult::Stop::kSupportEdge);
  CHECK_THAT(r.moved, WithinAbs(0.06, 1e-15));
  CHECK(r.carried == std::vector<int>{cube});
  CHECK(s.x[base] == -0.10);
  CHECK_NOTHROW(validate_scene({b.scene.model, s}));
  // at the edge: a push further moves nothing; one back is free, and the far edge stops it
  r = push_lateral(b.scene.model, s, cube, 0.01);
  CHECK(r.stop == PushResult::Stop::kSupportEdge);
  CHECK_THAT(r.moved, WithinAbs(0.0, 1e-15));
  r = push_lateral(b.scene.model, s, cube, -0.05);
  CHECK(r.stop == PushResult::Stop::kCompleted);
  CHECK(r.moved == 0.05);
  r = push_lateral(b.scene.model, s, cube, -1.0);
  CHECK(r.stop == PushResult::Stop::kSupportEdge);
  CHECK_THAT(r.moved, WithinAbs(0.07, 1e-15));
  CHECK_THAT(s.x[cube], WithinAbs(-0.16, 1e-15));
  CHECK_NOTHROW(validate_scene({b.scene.model, s}));
  CHECK(std::string(push_stop_name(r.stop)) == "support_edge");
}

// a 0.04 cube at the centre of a 0.20 square support turned 45 degrees (a diamond, its edges
// 0.10 from the centre): along +x its corner (0.02, 0.02) meets the edge x + z = 0.1 sqrt 2 after
// 0.1 sqrt 2 - 0.04; along the edge's normal (1, 1) / sqrt 2 after 0.1 - 0.04 / sqrt 2
TEST_CASE("stack push: support edges of a turned support, in any direction", "[push][stacks]") {
  for (int diagonal = 0; diagonal < 2; ++diagonal) {
    Builder b;
    const int support = b.add(ObjectKind::kCuboid, box_footprint(0.20, 0.20), 0.0, 0.25, 0.10);
    b.scene.state.yaw[support] = M_PI / 4;
    const int cube = b.on(support, ObjectKind::kCuboid, box_footprint(0.04, 0.04), 0.0, 0.25, 0.05);
    b.target(0.0, 0.50);
    validate_scene(b.scene);
    SceneState s = b.scene.state;
    const Vec2 dir = diagonal ? Vec2{1, 1} : Vec2{1, 0};
    const double expected = diagonal ? 0.1 - 0.04 / std::sqrt(2.0) : 0.1 * std::sqrt(2.0) - 0.04;
    const PushResult r = push_object(b.scene.model, s, cube, dir, 0.5);
    INFO("diagonal " << diagonal);
    CHECK(r.stop == PushResult::Stop::kSupportEdge);
    CHECK_THAT(r.moved, WithinAbs(expected, 1e-12));
    CHECK_NOTHROW(validate_scene({b.scene.model, s}));
  }
  // the geometry alone: nothing limits a motion parallel to every edge it could cross
  const std::vector<Vec2> outer = box_footprint(1.0, 1.0), inner = box_footprint(0.2, 0.2);
  CHECK(containment_time_of_impact({inner.data(), 4}, {outer.data(), 4}, {0, -1}, 1.0) ==
        Approx(0.4).epsilon(1e-14));
  CHECK(containment_time_of_impact({inner.data(), 4}, {outer.data(), 4}, {0, -1}, 0.3) == kInf);
}

// two cubes on a base (x in [-0.20, 0.05]): the first pushed right meets the second after 0.06;
// the second (with a small cube on it) reaches the base's right edge 0.08 later, which stops the
// whole push
TEST_CASE("stack push: a met upper object at its support's edge stops the chain",
          "[push][stacks]") {
  Builder b;
  const int base = b.box(-0.20, 0.05, 0.15, 0.10);
  const int first = b.on(base, ObjectKind::kCuboid, box_footprint(0.04, 0.04), -0.15, 0.15, 0.05);
  const int second = b.on(base, ObjectKind::kCuboid, box_footprint(0.04, 0.04), -0.05, 0.15, 0.05);
  const int small = b.on(second, ObjectKind::kCuboid, box_footprint(0.02, 0.02), -0.05, 0.15, 0.03);
  b.target(0.15, 0.40);
  validate_scene(b.scene);
  SceneState s = b.scene.state;
  const PushResult r = push_lateral(b.scene.model, s, first, 0.20);
  CHECK(r.stop == PushResult::Stop::kSupportEdge);
  CHECK_THAT(r.moved, WithinAbs(0.14, kEps));
  CHECK(r.carried == std::vector<int>{first, second, small});
  CHECK_THAT(s.x[second], WithinAbs(0.03, 1e-15));
  CHECK_THAT(s.x[small], WithinAbs(0.03, 1e-15));
  CHECK(s.x[base] == b.scene.state.x[base]);
  CHECK_NOTHROW(validate_scene({b.scene.model, s}));
}

// A 0.06 cube on a base box (x in [-0.20, 0.10], z in [0.10, 0.30]), at x in [-0.07, -0.01]:
// its left slot (x in [-0.08, -0.07]) passes over the base and over a low floor box in front
// of it; a box as tall as the cube's level blocks it. The free run ends at the base's edges:
// 0.11 to the right, 0.13 to the left (less a blade thickness with the margin).
TEST_CASE("stack push: the blade's slot at the pushed object's level", "[push][stacks]") {
  for (double front_height : {0.05, 0.15}) {
    Builder b;
    const int base = b.box(-0.20, 0.10, 0.20, 0.20);
    const int cube = b.on(base, ObjectKind::kCuboid, box_footprint(0.06, 0.06), -0.04, 0.25, 0.06);
    b.add(ObjectKind::kCuboid, box_footprint(0.08, 0.06), -0.08, 0.05, front_height);
    b.target(0.18, 0.45);
    validate_scene(b.scene);
    std::vector<Vec2> world;
    std::vector<double> levels;
    const ChainPolygons view = chain_polygons(b.scene.model, b.scene.state, world, levels);
    REQUIRE(view.stacked());
    for (bool margin : {false, true}) {
      INFO("front box " << front_height << " m, blade margin " << margin);
      const double blade = 0.01, less = margin ? blade : 0.0;
      std::vector<EdgePush> cube_pushes;
      for (const EdgePush& e :
           edge_pushes(view, kInside, b.scene.model.target, blade, margin, false, 0.01))
        if (e.object == cube) cube_pushes.push_back(e);
      const bool blocked = front_height > 0.10;
      REQUIRE(cube_pushes.size() == (blocked ? 1u : 2u));
      const EdgePush& right = cube_pushes.back();  // blade at the right edge, pushing left
      CHECK(right.side == 1);
      CHECK_THAT(right.distance, WithinAbs(-(0.13 - less), 1e-15));
      if (!blocked) {
        CHECK(cube_pushes.front().side == -1);
        CHECK_THAT(cube_pushes.front().distance, WithinAbs(0.11 - less, 1e-15));
      }
    }
  }
  // the level rule alone: a square's slot is clear of one above its top, blocked by one
  // overlapping its height range
  for (double b0 : {0.06, 0.03}) {
    RawPolygons p;
    p.add(0.0, 0.20, 0.0, 0.05);
    p.add(-0.035, 0.05, b0, 0.05, -1, 0.02);  // over the pushed square's left slot
    const std::vector<EdgePush> pushes =
        edge_pushes(p.view(), kInside, -1, 0.01, false, false, 0.01);
    int left = 0;
    for (const EdgePush& e : pushes) left += e.object == 0 && e.side == -1;
    CHECK(left == (b0 > 0.05 ? 1 : 0));
  }
}

namespace {

// a copy of `scene` with one more object, when the result is a valid scene
bool try_add(Scene& scene, ObjectKind kind, const std::vector<Vec2>& fp, double x, double z,
             double yaw, double height, int support) {
  Scene c = scene;
  c.model.add_object(kind, fp, height, {90, 90, 90});
  c.state.x.push_back(x);
  c.state.z.push_back(z);
  c.state.yaw.push_back(yaw);
  c.state.support.push_back(support);
  try {
    validate_scene(c);
  } catch (const Error&) {
    return false;
  }
  scene = std::move(c);
  return true;
}

// A random stacked scene on the default shelf: the target on the floor, boxes on the floor,
// boxes on some of them and on some of those (turned at random in the odd scenes)
Scene random_stacked_scene(uint64_t seed) {
  Rng rng(stream_key(seed, {43, 1}));
  const bool turned = seed % 2 == 1;
  Scene scene;
  scene.model.target_contact =
      seed % 4 < 2 ? SceneModel::TargetContact::kCarried : SceneModel::TargetContact::kStops;
  scene.state.support.clear();
  REQUIRE(try_add(scene, ObjectKind::kTarget, box_footprint(0.07, 0.07), rng.uniform(-0.2, 0.2),
                  rng.uniform(0.3, 0.5), 0, 0.07, -1));
  for (int tries = 0; tries < 60 && scene.model.object_count() < 8; ++tries)
    try_add(scene, ObjectKind::kCuboid,
            box_footprint(rng.uniform(0.05, 0.16), rng.uniform(0.05, 0.16)),
            rng.uniform(-0.22, 0.22), rng.uniform(0.04, 0.52), turned ? rng.uniform(0, M_PI) : 0,
            rng.uniform(0.04, 0.12), -1);
  for (int tries = 0; tries < 200 && scene.model.object_count() < 14; ++tries) {
    const int n = static_cast<int>(scene.model.object_count());
    const int k = static_cast<int>(rng.uniform_int(0, n - 1));
    if (k == scene.model.target || stack_level(scene.state, static_cast<size_t>(k)) >= 2) continue;
    const std::vector<Vec2> fp = world_footprint(scene.model, scene.state, static_cast<size_t>(k));
    const Box2 bk = polygon_bounds({fp.data(), fp.size()});
    const double size = 0.25 * std::min(bk.max_x - bk.min_x, bk.max_z - bk.min_z);
    try_add(scene, ObjectKind::kCuboid,
            box_footprint(rng.uniform(0.5, 1.5) * size, rng.uniform(0.5, 1.5) * size),
            rng.uniform(bk.min_x, bk.max_x), rng.uniform(bk.min_z, bk.max_z),
            turned ? rng.uniform(0, M_PI) : 0, rng.uniform(0.02, 0.08), k);
  }
  return scene;
}

}  // namespace

// invariants after every random push (lateral and in any direction) on random stacked scenes:
// the scene stays valid (stacks stable within their supports, no overlaps where levels meet,
// inside the walls), objects not carried keep their poses, the moving set holds everything
// above each of its objects, an object that joined with its support (after it in the chain)
// kept its place on it, and one that was moving first got further along the push
TEST_CASE("stack push: random pushes keep random stacked scenes valid", "[push][stacks]") {
  int stacked_scenes = 0, edge_stops = 0, slid = 0;
  for (uint64_t seed = 0; seed < 24; ++seed) {
    const Scene scene = random_stacked_scene(seed);
    stacked_scenes += is_stacked(scene.state);
    SceneState s = scene.state;
    const int n = static_cast<int>(scene.model.object_count());
    Rng rng(stream_key(seed, {43, 2}));
    for (int step = 0; step < 30; ++step) {
      int i = static_cast<int>(rng.uniform_int(0, n - 1));
      if (i == scene.model.target) i = (i + 1) % n;
      const double a = step % 3 ? (rng.uniform() < 0.5 ? 0 : M_PI) : rng.uniform(0, 2 * M_PI);
      const Vec2 dir{std::cos(a), std::sin(a)};
      const double distance = rng.uniform(0, 0.3);
      const SceneState before = s;
      const PushResult r = push_object(scene.model, s, i, dir, distance);
      INFO("seed " << seed << " step " << step);
      REQUIRE_NOTHROW(validate_scene({scene.model, s}));
      CHECK(r.moved <= distance);
      REQUIRE(r.carried.front() == i);
      edge_stops += r.stop == PushResult::Stop::kSupportEdge;
      if (scene.model.target_contact == SceneModel::TargetContact::kStops)
        CHECK_FALSE(contains(r.carried, scene.model.target));
      for (int j = 0; j < n; ++j)
        if (!contains(r.carried, j)) {
          CHECK(s.x[j] == before.x[j]);
          CHECK(s.z[j] == before.z[j]);
        }
      auto shift = [&](int j) { return Vec2{s.x[j] - before.x[j], s.z[j] - before.z[j]}; };
      auto index = [&](int j) {
        return std::find(r.carried.begin(), r.carried.end(), j) - r.carried.begin();
      };
      for (int j : r.carried) {
        for (int above : objects_above(s, static_cast<size_t>(j)))
          CHECK(contains(r.carried, above));
        const int k = support_of(s, static_cast<size_t>(j));
        if (k < 0) continue;
        if (!contains(r.carried, k)) {
          ++slid;
          continue;
        }
        const Vec2 d = shift(j) - shift(k);
        if (index(j) > index(k)) {
          CHECK_THAT(d.x, WithinAbs(0.0, 1e-12));
          CHECK_THAT(d.z, WithinAbs(0.0, 1e-12));
        } else {
          CHECK(dot(d, dir) >= -1e-12);
          CHECK_THAT(cross(d, dir), WithinAbs(0.0, 1e-12));
        }
      }
    }
  }
  // the scenes and pushes exercised what they test
  CHECK(stacked_scenes >= 20);
  CHECK(edge_stops > 20);
  CHECK(slid > 20);
}

// the stacked code path on a flat scene (levels all on the floor, no supports) computes the
// flat physics' results bit for bit: pushes in any direction and edge pushes, on generated scenes
TEST_CASE("stack push: the stacked path on flat scenes gives the flat results bit for bit",
          "[push][stacks]") {
  for (uint64_t seed = 0; seed < 12; ++seed) {
    GeneratorConfig config;
    config.occluders = 4 + 2 * static_cast<int>(seed % 4);
    config.random_yaw = seed % 2 == 1;
    const Scene scene = generate_scene(config, seed);
    const SceneModel& m = scene.model;
    const int n = static_cast<int>(m.object_count());
    const std::vector<double> zeros(static_cast<size_t>(n), 0.0);
    const std::vector<int32_t> floor(static_cast<size_t>(n), -1);
    SceneState flat = scene.state, levelled = scene.state;
    Rng rng(stream_key(seed, {43, 3}));
    for (int step = 0; step < 20; ++step) {
      INFO("seed " << seed << " step " << step);
      std::vector<Vec2> wf, wl;
      world_footprints(m, flat, wf);
      world_footprints(m, levelled, wl);
      const ChainPolygons pf{&wf, m.footprint_offset.data(), m.footprint_count.data(), n};
      ChainPolygons pl{&wl, m.footprint_offset.data(), m.footprint_count.data(), n};
      pl.base = zeros.data();
      pl.height = m.height.data();
      pl.support = floor.data();
      const Box2 inside = shelf_interior(m.shelf);
      const std::vector<EdgePush> ef =
          edge_pushes(pf, inside, m.target, 0.01, seed % 2 == 1, true, 0.01);
      const std::vector<EdgePush> el =
          edge_pushes(pl, inside, m.target, 0.01, seed % 2 == 1, true, 0.01);
      REQUIRE(ef.size() == el.size());
      for (size_t k = 0; k < ef.size(); ++k) {
        CHECK(ef[k].object == el[k].object);
        CHECK(ef[k].side == el[k].side);
        CHECK(ef[k].distance == el[k].distance);
        CHECK(ef[k].q_z == el[k].q_z);
      }
      int i = static_cast<int>(rng.uniform_int(0, n - 1));
      if (i == m.target) i = (i + 1) % n;
      const double a = step % 2 ? rng.uniform(0, 2 * M_PI) : (rng.uniform() < 0.5 ? 0 : M_PI);
      const Vec2 dir{std::cos(a), std::sin(a)};
      const double distance = rng.uniform(0, 0.3);
      const bool stops = step % 3 == 0;
      const ChainPush rf =
          push_chain(pf, inside, m.target, stops, i, dir, distance, flat.x.data(), flat.z.data());
      const ChainPush rl = push_chain(pl, inside, m.target, stops, i, dir, distance,
                                      levelled.x.data(), levelled.z.data());
      CHECK(rf.moved == rl.moved);
      CHECK(rf.carried == rl.carried);
      CHECK(rf.stop == rl.stop);
      REQUIRE(flat.x == levelled.x);
      REQUIRE(flat.z == levelled.z);
      CHECK(std::memcmp(wf.data(), wl.data(), wf.size() * sizeof(Vec2)) == 0);
    }
  }
}

// the simulator's step and the optimum's true-state pushes on a stacked scene (the target hidden
// behind the base): the upper cube's edge pushes run to its support's edge, the blade at its
// level, and the step reports the stop
TEST_CASE("stack push: Env steps and the optimum's pushes on a stacked scene", "[push][stacks]") {
  Builder b;
  const int base = b.box(-0.20, 0.00, 0.15, 0.10);
  const int cube = b.on(base, ObjectKind::kCuboid, box_footprint(0.08, 0.08), -0.10, 0.15, 0.08);
  b.target(-0.10, 0.40);
  validate_scene(b.scene);
  OptimalOptions options;
  options.candidates.blade_margin = false;
  options.half_steps = false;
  int cube_pushes = 0;
  for (const OptimalPush& p : true_state_pushes(b.scene.model, b.scene.state, options)) {
    if (p.object != cube) continue;
    ++cube_pushes;
    CHECK_THAT(std::abs(p.action.distance), WithinAbs(0.06, 1e-15));
    CHECK_THAT(p.action.q_shelf[1], WithinAbs(0.10 + options.candidates.blade_height, 1e-15));
  }
  CHECK(cube_pushes == 2);

  EnvConfig config;
  config.allow_unseen_labels = true;
  Env env(config);
  env.reset(b.scene, 1);
  REQUIRE_FALSE(env.done());
  env.observe();
  PushAction push;
  push.label = seg_id_of_object(cube);
  push.side = -1;
  push.distance = 0.10;
  const EnvStep step = env.step(push);
  CHECK(step.object == cube);
  CHECK(step.stop == PushResult::Stop::kSupportEdge);
  CHECK_THAT(step.actual_distance, WithinAbs(0.06, 1e-15));
  CHECK(step.chain == std::vector<int>{cube});
}

// after stacked pushes the incremental render (the moved objects' rectangles at their levels)
// gives a full render's observation; the optimum plans on a stacked scene (the target behind a
// base carrying a cube) and its plan, replayed, keeps the stack valid and reveals the target
TEST_CASE("stack push: incremental renders and the optimum on a stacked scene", "[push][stacks]") {
  Builder b;
  const int base = b.box(-0.20, 0.00, 0.15, 0.10);
  const int cube = b.on(base, ObjectKind::kCuboid, box_footprint(0.08, 0.08), -0.10, 0.15, 0.08);
  b.on(cube, ObjectKind::kCuboid, box_footprint(0.04, 0.04), -0.11, 0.15, 0.05);
  b.target(-0.10, 0.40);
  validate_scene(b.scene);

  EnvConfig incremental, full;
  incremental.allow_unseen_labels = full.allow_unseen_labels = true;
  full.incremental_render = false;
  Env a(incremental), c(full);
  a.reset(b.scene, 1);
  c.reset(b.scene, 1);
  const std::vector<std::pair<int, double>> pushes = {
      {cube, 0.10}, {base, 0.12}, {cube, -0.03}, {base, -0.30}};
  for (const auto& [object, distance] : pushes) {
    if (a.done()) break;
    a.observe();
    c.observe();
    PushAction push;
    push.label = seg_id_of_object(object);
    push.distance = distance;
    const EnvStep sa = a.step(push), sc = c.step(push);
    CHECK(sa.chain == sc.chain);
    const Observation oa = a.observe(), oc = c.observe();
    CHECK(oa.depth == oc.depth);
    CHECK(oa.labels == oc.labels);
    CHECK(oa.target_mask == oc.target_mask);
    CHECK(sa.visible_fraction == sc.visible_fraction);
  }

  const OptimalResult r = plan_optimal(b.scene, 3, 0.5);
  REQUIRE(r.status == OptimalStatus::kSolved);
  REQUIRE_FALSE(r.plan.empty());
  SceneState s = b.scene.state;
  for (const OptimalPush& p : r.plan) {
    push_lateral(b.scene.model, s, p.object, p.action.distance);
    CHECK_NOTHROW(validate_scene({b.scene.model, s}));
  }
  Renderer renderer(b.scene.model);
  renderer.set_state(s);
  Frame frame;
  renderer.render(frame);
  CHECK(target_visible_fraction(b.scene.model, s, frame) >= 0.5);
}
