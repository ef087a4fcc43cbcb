// Pushes: hand-computed chains, wall and target stops, 2D directions, no tunnelling, and the
// swept push distance against an independent small-step reference.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/engine/scene.hpp"

using namespace laxray;

namespace {

// Catch's default Approx allows a relative 1e-5: far too loose for hand-computed values
inline Approx near(double v) {
  return Approx(v).epsilon(1e-12);
}

// contacts stop 1e-9 short of touching; hand-computed positions agree to this
constexpr double kEps = 1e-8;

// a scene built by hand on the default shelf (x in [-0.25, 0.25], z in [0, 0.56])
struct Builder {
  Scene scene;
  int add(ObjectKind kind, const std::vector<Vec2>& fp, double x, double z, double yaw = 0,
          double height = 0.1) {
    const int i = static_cast<int>(scene.model.add_object(kind, fp, height, {100, 100, 100}));
    scene.state.x.push_back(x);
    scene.state.z.push_back(z);
    scene.state.yaw.push_back(yaw);
    return i;
  }
  int box(double x, double z, double side = 0.04) {
    return add(ObjectKind::kCuboid, box_footprint(side, side), x, z);
  }
  int target(double x, double z) {
    return add(ObjectKind::kTarget, box_footprint(0.07, 0.07), x, z, 0, 0.07);
  }
};

// the pushed object moves by exactly `moved` along the (normalised) direction
void check_displacement(const SceneState& before, const SceneState& after, int i, Vec2 dir,
                        const PushResult& r) {
  const double len = std::sqrt(dot(dir, dir));
  CHECK(after.x[i] - before.x[i] == near(r.moved * dir.x / len).margin(1e-12));
  CHECK(after.z[i] - before.z[i] == near(r.moved * dir.z / len).margin(1e-12));
  REQUIRE_FALSE(r.carried.empty());
  CHECK(r.carried.front() == i);
}

}  // namespace

// three boxes in a row at x = -0.2, -0.1, 0 (0.04 wide: gaps 0.06): a push of 0.15 closes
// both gaps and carries all three for the last 0.03
TEST_CASE("push: chain of three boxes moves together", "[push]") {
  Builder b;
  const int t = b.target(0.2, 0.5);
  const int b0 = b.box(-0.2, 0.1), b1 = b.box(-0.1, 0.1), b2 = b.box(0.0, 0.1);
  validate_scene(b.scene);
  SceneState s = b.scene.state;
  const PushResult r = push_object(b.scene.model, s, b0, {1, 0}, 0.15);
  CHECK(r.moved == near(0.15).margin(1e-12));
  CHECK(r.stop == PushResult::Stop::kCompleted);
  CHECK(r.carried == std::vector<int>{b0, b1, b2});
  CHECK(s.x[b0] == near(-0.05).margin(kEps));
  CHECK(s.x[b1] == near(-0.01).margin(kEps));
  CHECK(s.x[b2] == near(0.03).margin(kEps));
  // nothing moves in z, the target not at all
  CHECK(s.z == b.scene.state.z);
  CHECK(s.x[t] == b.scene.state.x[t]);
  check_displacement(b.scene.state, s, b0, {1, 0}, r);
  validate_scene({b.scene.model, s});

  // a push shorter than the first gap moves only the pushed box
  SceneState s2 = b.scene.state;
  const PushResult r2 = push_object(b.scene.model, s2, b0, {1, 0}, 0.05);
  CHECK(r2.carried == std::vector<int>{b0});
  CHECK(s2.x[b0] == near(-0.15).margin(1e-12));
  CHECK(s2.x[b1] == b.scene.state.x[b1]);
}

// the chain is found in contact order even when objects are listed in another order
TEST_CASE("push: carried lists objects in contact order", "[push]") {
  Builder b;
  b.target(0.2, 0.5);
  const int far = b.box(0.0, 0.1), near = b.box(-0.1, 0.1), pusher = b.box(-0.2, 0.1);
  SceneState s = b.scene.state;
  const PushResult r = push_object(b.scene.model, s, pusher, {1, 0}, 0.15);
  CHECK(r.carried == std::vector<int>{pusher, near, far});
}

// the returned distance is the gap to the wall: 0.25 - 0.12 to the right, 0.08 + 0.25 to the left
TEST_CASE("push: a wall stops the push at the gap", "[push]") {
  Builder b;
  b.target(-0.2, 0.5);
  const int i = b.box(0.1, 0.1);
  SECTION("right wall") {
    SceneState s = b.scene.state;
    const PushResult r = push_lateral(b.scene.model, s, i, 0.5);
    CHECK(r.stop == PushResult::Stop::kWall);
    CHECK(r.moved == near(0.13).margin(1e-12));
    CHECK(s.x[i] == near(0.23).margin(1e-12));
    check_displacement(b.scene.state, s, i, {1, 0}, r);
    // already touching the wall: no motion at all
    const PushResult again = push_lateral(b.scene.model, s, i, 0.1);
    CHECK(again.stop == PushResult::Stop::kWall);
    CHECK(again.moved == near(0).margin(1e-12));
  }
  SECTION("left wall, negative lateral distance") {
    SceneState s = b.scene.state;
    const PushResult r = push_lateral(b.scene.model, s, i, -1.0);
    CHECK(r.stop == PushResult::Stop::kWall);
    CHECK(r.moved == near(0.33).margin(1e-12));
    CHECK(s.x[i] == near(-0.23).margin(1e-12));
  }
  SECTION("back wall and front edge") {
    SceneState s = b.scene.state;
    const PushResult r = push_object(b.scene.model, s, i, {0, 1}, 1.0);
    CHECK(r.stop == PushResult::Stop::kWall);
    CHECK(r.moved == near(0.56 - 0.12).margin(1e-12));
    SceneState s2 = b.scene.state;
    const PushResult r2 = push_object(b.scene.model, s2, i, {0, -1}, 1.0);
    CHECK(r2.stop == PushResult::Stop::kWall);
    CHECK(r2.moved == near(0.08).margin(1e-12));
  }
  SECTION("a push that ends exactly short of the wall completes") {
    SceneState s = b.scene.state;
    const PushResult r = push_lateral(b.scene.model, s, i, 0.1);
    CHECK(r.stop == PushResult::Stop::kCompleted);
    CHECK(r.moved == near(0.1).margin(1e-12));
  }
}

// box0 closes 0.16 to box1, then box1 closes 0.13 to the wall: 0.29 in all
TEST_CASE("push: a chain stops when its last object meets the wall", "[push]") {
  Builder b;
  b.target(-0.2, 0.5);
  const int b0 = b.box(-0.1, 0.1), b1 = b.box(0.1, 0.1);
  SceneState s = b.scene.state;
  const PushResult r = push_lateral(b.scene.model, s, b0, 1.0);
  CHECK(r.stop == PushResult::Stop::kWall);
  CHECK(r.moved == near(0.29).margin(kEps));
  CHECK(s.x[b1] == near(0.23).margin(kEps));
  CHECK(s.x[b0] == near(0.19).margin(kEps));
  CHECK(r.carried == std::vector<int>{b0, b1});
  validate_scene({b.scene.model, s});
}

// under TargetContact::kStops (our earlier rule) the target (x in [0.065, 0.135]) never moves;
// a chain that reaches it stops there
TEST_CASE("push: with target_contact stops the target stops the chain and never moves", "[push]") {
  Builder b;
  b.scene.model.target_contact = SceneModel::TargetContact::kStops;
  const int t = b.target(0.1, 0.1);
  SECTION("one box: stops after the 0.145 gap") {
    const int i = b.box(-0.1, 0.1);
    SceneState s = b.scene.state;
    const PushResult r = push_lateral(b.scene.model, s, i, 0.3);
    CHECK(r.stop == PushResult::Stop::kTarget);
    CHECK(r.moved == near(0.145).margin(kEps));
    CHECK(r.moved <= 0.145);
    CHECK(s.x[t] == b.scene.state.x[t]);
    CHECK(s.z[t] == b.scene.state.z[t]);
    CHECK(std::find(r.carried.begin(), r.carried.end(), t) == r.carried.end());
    validate_scene({b.scene.model, s});
  }
  SECTION("two boxes: 0.06 to the second box, 0.145 more to the target") {
    const int b0 = b.box(-0.2, 0.1), b1 = b.box(-0.1, 0.1);
    SceneState s = b.scene.state;
    const PushResult r = push_lateral(b.scene.model, s, b0, 0.3);
    CHECK(r.stop == PushResult::Stop::kTarget);
    CHECK(r.moved == near(0.205).margin(kEps));
    CHECK(s.x[b0] == near(0.005).margin(kEps));
    CHECK(s.x[b1] == near(0.045).margin(kEps));
    CHECK(s.x[t] == b.scene.state.x[t]);
    CHECK(r.carried == std::vector<int>{b0, b1});
  }
  SECTION("a push that ends before the target completes") {
    const int i = b.box(-0.1, 0.1);
    SceneState s = b.scene.state;
    const PushResult r = push_lateral(b.scene.model, s, i, 0.1);
    CHECK(r.stop == PushResult::Stop::kCompleted);
    CHECK(r.moved == near(0.1).margin(1e-12));
  }
}

// the paper's FOSS (§V, the default): a chain that meets the target carries it like any object
// and stops at the wall. Target x in [0.065, 0.135], wall at 0.25.
TEST_CASE("push: by default a chain carries the target to the wall", "[push]") {
  Builder b;
  CHECK(b.scene.model.target_contact == SceneModel::TargetContact::kCarried);
  const int t = b.target(0.1, 0.1);
  SECTION("one box: 0.145 to the target, then both together until the target meets the wall") {
    const int i = b.box(-0.1, 0.1);
    SceneState s = b.scene.state;
    const PushResult r = push_lateral(b.scene.model, s, i, 0.3);
    CHECK(r.stop == PushResult::Stop::kWall);
    // the target's right edge travels 0.25 - 0.135 = 0.115 after contact
    CHECK(r.moved == near(0.145 + 0.115).margin(kEps));
    CHECK(s.x[t] == near(0.1 + 0.115).margin(kEps));
    CHECK(r.carried == std::vector<int>{i, t});
    validate_scene({b.scene.model, s});
  }
  SECTION("a push that ends 0.05 past the contact moves the target 0.05") {
    const int i = b.box(-0.1, 0.1);
    SceneState s = b.scene.state;
    const PushResult r = push_lateral(b.scene.model, s, i, 0.195);
    CHECK(r.stop == PushResult::Stop::kCompleted);
    CHECK(r.moved == near(0.195).margin(1e-12));
    CHECK(s.x[t] == near(0.15).margin(kEps));
  }
  SECTION("a push that ends before the target leaves it where it is") {
    const int i = b.box(-0.1, 0.1);
    SceneState s = b.scene.state;
    push_lateral(b.scene.model, s, i, 0.1);
    CHECK(s.x[t] == b.scene.state.x[t]);
  }
}

// bad requests throw laxray::Error and leave the state untouched
TEST_CASE("push: bad requests are errors", "[push]") {
  Builder b;
  const int t = b.target(0.1, 0.1);
  const int i = b.box(-0.1, 0.1);
  const SceneModel& m = b.scene.model;
  SceneState s = b.scene.state;
  CHECK_THROWS_AS(push_object(m, s, t, {1, 0}, 0.1), Error);
  CHECK_THROWS_WITH(push_lateral(m, s, t, -0.1), Catch::Contains("target"));
  CHECK_THROWS_WITH(push_object(m, s, 2, {1, 0}, 0.1), Catch::Contains("object id 2"));
  CHECK_THROWS_AS(push_object(m, s, -1, {1, 0}, 0.1), Error);
  CHECK_THROWS_AS(push_object(m, s, i, {1, 0}, -0.1), Error);
  CHECK_THROWS_AS(push_object(m, s, i, {1, 0}, std::nan("")), Error);
  CHECK_THROWS_AS(push_object(m, s, i, {1, 0}, kInf), Error);
  CHECK_THROWS_AS(push_object(m, s, i, {0, 0}, 0.1), Error);
  CHECK_THROWS_AS(push_object(m, s, i, {std::nan(""), 0}, 0.1), Error);
  CHECK_THROWS_AS(push_object(m, s, i, {kInf, 0}, 0.1), Error);
  CHECK(s == b.scene.state);
  // a zero-length push is allowed and moves nothing
  const PushResult r = push_object(m, s, i, {1, 0}, 0.0);
  CHECK(r.moved == 0.0);
  CHECK(s == b.scene.state);
}

// 2D pushes: the direction is normalised; a diagonal push meets a box's face at d = 0.06 per
// axis (A's right face 0.02 -> B's left face 0.08), then both travel the remaining 0.04 per axis
TEST_CASE("push: 2D directions", "[push]") {
  Builder b;
  b.target(-0.2, 0.5);
  SECTION("unnormalised direction (3, 4)") {
    const int i = b.box(0.0, 0.2);
    SceneState s = b.scene.state;
    const PushResult r = push_object(b.scene.model, s, i, {3, 4}, 0.1);
    CHECK(r.moved == near(0.1).margin(1e-12));
    CHECK(s.x[i] == near(0.06).margin(1e-12));
    CHECK(s.z[i] == near(0.28).margin(1e-12));
    check_displacement(b.scene.state, s, i, {3, 4}, r);
  }
  SECTION("diagonal push carries a box met face-on") {
    const int a = b.box(0.0, 0.1), c = b.box(0.1, 0.19);
    SceneState s = b.scene.state;
    const double r2 = 1 / std::sqrt(2.0);
    const PushResult r = push_object(b.scene.model, s, a, {r2, r2}, 0.1 * std::sqrt(2.0));
    CHECK(r.stop == PushResult::Stop::kCompleted);
    CHECK(r.carried == std::vector<int>{a, c});
    CHECK(s.x[a] == near(0.1).margin(kEps));
    CHECK(s.z[a] == near(0.2).margin(kEps));
    CHECK(s.x[c] == near(0.14).margin(kEps));
    CHECK(s.z[c] == near(0.23).margin(kEps));
    validate_scene({b.scene.model, s});
  }
  SECTION("diagonal push into the back-right corner stops at the nearer wall") {
    const int a = b.box(0.1, 0.4);
    SceneState s = b.scene.state;
    const double r2 = 1 / std::sqrt(2.0);
    const PushResult r = push_object(b.scene.model, s, a, {r2, r2}, 1.0);
    // right wall after 0.13 per axis, back wall after 0.14 per axis
    CHECK(r.stop == PushResult::Stop::kWall);
    CHECK(r.moved == near(0.13 * std::sqrt(2.0)).margin(1e-12));
    CHECK(s.x[a] == near(0.23).margin(1e-12));
    CHECK(s.z[a] == near(0.53).margin(1e-12));
  }
}

// a box turned by 45 degrees reaches 0.02 sqrt2 to the right of its centre; the box ahead has
// its left face at -0.02, so the gap is 0.08 - 0.02 sqrt2
TEST_CASE("push: rotated object makes contact with its corner", "[push]") {
  Builder b;
  b.target(-0.2, 0.5);
  const int d = b.add(ObjectKind::kCuboid, box_footprint(0.04, 0.04), -0.1, 0.1, M_PI / 4);
  const int c = b.box(0.0, 0.1);
  validate_scene(b.scene);
  SceneState s = b.scene.state;
  const PushResult r = push_lateral(b.scene.model, s, d, 0.1);
  const double gap = 0.08 - 0.02 * std::sqrt(2.0);
  CHECK(r.carried == std::vector<int>{d, c});
  CHECK(s.x[d] == near(0.0).margin(kEps));
  CHECK(s.x[c] == near(0.1 - gap).margin(kEps));
  CHECK(s.yaw[d] == b.scene.state.yaw[d]);
}

// sliding along a touching face is not a contact: the box passes its neighbour untouched
TEST_CASE("push: sliding past a touching object carries nothing", "[push]") {
  Builder b;
  b.target(-0.2, 0.5);
  const int a = b.box(-0.1, 0.1);     // z in [0.08, 0.12]
  const int c = b.box(0.05, 0.14);    // z in [0.12, 0.16]: touches a's top face line
  const int e = b.box(0.05, 0.0599);  // z in [0.0399, 0.0799]: just below
  SceneState s = b.scene.state;
  const PushResult r = push_lateral(b.scene.model, s, a, 0.2);
  CHECK(r.carried == std::vector<int>{a});
  CHECK(r.stop == PushResult::Stop::kCompleted);
  CHECK(s.x[c] == b.scene.state.x[c]);
  CHECK(s.x[e] == b.scene.state.x[e]);
  CHECK(s.x[a] == near(0.1).margin(1e-12));
}

// continuous collision: a large push never jumps through a thin object (0.002 m, then 1e-4 m)
TEST_CASE("push: no tunnelling through thin objects", "[push]") {
  for (double thickness : {0.002, 1e-4}) {
    for (double distance : {1.0, 100.0}) {
      Builder b;
      b.target(-0.2, 0.5);
      const int pusher = b.box(-0.1, 0.2);
      const int thin = b.add(ObjectKind::kPolygon, box_footprint(thickness, 0.2), 0.05, 0.2);
      SceneState s = b.scene.state;
      const PushResult r = push_lateral(b.scene.model, s, pusher, distance);
      // 0.049.. - (-0.08) to the thin object, then the thin object to the wall
      const double to_thin = 0.05 - thickness / 2 + 0.08;
      const double to_wall = 0.25 - (0.05 + thickness / 2);
      CHECK(r.stop == PushResult::Stop::kWall);
      CHECK(r.moved == near(to_thin + to_wall).margin(kEps));
      CHECK(r.carried == std::vector<int>{pusher, thin});
      CHECK(s.x[thin] == near(0.25 - thickness / 2).margin(kEps));
      CHECK(s.x[pusher] + 0.02 <= s.x[thin] - thickness / 2 + 1e-12);
      validate_scene({b.scene.model, s});
    }
  }
  // a fast slanted thin object at a yaw: still carried, never overlapped
  Builder b;
  b.target(-0.2, 0.5);
  const int pusher = b.box(-0.15, 0.25);
  const int thin = b.add(ObjectKind::kPolygon, box_footprint(0.001, 0.15), 0.0, 0.25, 0.3);
  SceneState s = b.scene.state;
  const PushResult r = push_lateral(b.scene.model, s, pusher, 50.0);
  CHECK(r.stop == PushResult::Stop::kWall);
  CHECK(std::find(r.carried.begin(), r.carried.end(), thin) != r.carried.end());
  CHECK(s.x[thin] > b.scene.state.x[thin]);
  validate_scene({b.scene.model, s});
}

// ---------------------------------------------------------------------------------------------
// Small-step reference. Overlap is decided by clipping (Sutherland-Hodgman) and the clearance
// by vertex-segment distances: both independent of the engine's separating-axis code.

namespace {

double area(const std::vector<Vec2>& p) {
  double a = 0;
  for (size_t i = 0; i < p.size(); ++i) a += cross(p[i], p[(i + 1) % p.size()]);
  return 0.5 * a;
}

// area of the intersection of two convex CCW polygons
double clip_area(std::vector<Vec2> subject, const std::vector<Vec2>& clip) {
  for (size_t e = 0; e < clip.size() && !subject.empty(); ++e) {
    const Vec2 a = clip[e], b = clip[(e + 1) % clip.size()];
    auto inside = [&](Vec2 p) { return cross(b - a, p - a) >= 0; };
    std::vector<Vec2> out;
    for (size_t i = 0; i < subject.size(); ++i) {
      const Vec2 p = subject[i], q = subject[(i + 1) % subject.size()];
      const bool ip = inside(p), iq = inside(q);
      if (ip) out.push_back(p);
      if (ip != iq) {
        const double dp = cross(b - a, p - a), dq = cross(b - a, q - a);
        out.push_back(p + (dp / (dp - dq)) * (q - p));
      }
    }
    subject = out;
  }
  return subject.size() < 3 ? 0.0 : area(subject);
}

double point_segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double t = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
  const Vec2 d = p - (a + t * ab);
  return std::sqrt(dot(d, d));
}

// Euclidean distance between two disjoint convex polygons
double polygon_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  double d = kInf;
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j) {
      d = std::min(d, point_segment_distance(a[i], b[j], b[(j + 1) % b.size()]));
      d = std::min(d, point_segment_distance(b[j], a[i], a[(i + 1) % a.size()]));
    }
  return d;
}

// a random convex polygon of 3..16 vertices around the origin, radius up to `radius`
std::vector<Vec2> random_convex(Rng& rng, double radius) {
  for (;;) {
    const int n = static_cast<int>(rng.uniform_int(3, 16));
    std::vector<Vec2> pts;
    for (int k = 0; k < n; ++k) {
      const double a = rng.uniform(0, 2 * M_PI), r = radius * rng.uniform(0.4, 1.0);
      pts.push_back({r * std::cos(a), r * std::sin(a)});
    }
    std::vector<Vec2> h = convex_hull(pts);
    if (h.size() >= 3 && polygon_is_convex_ccw({h.data(), h.size()}) && area(h) > 1e-5) return h;
  }
}

std::vector<Vec2> moved(const std::vector<Vec2>& p, Vec2 d) {
  std::vector<Vec2> out = p;
  for (Vec2& v : out) v = v + d;
  return out;
}

// Reference push of `a` towards a static `b` inside the interior box: sample t = k h and
// return [last good sample, first bad sample] (both = distance when nothing is met). Samples
// inside the current clearance are skipped: no translation shorter than it can touch anything.
struct Bracket {
  double lo, hi;
};
Bracket stepped_push(const std::vector<Vec2>& a, const std::vector<Vec2>& b, const Box2& in,
                     Vec2 dir, double distance, double h) {
  auto state = [&](double t, double& clearance) {
    const std::vector<Vec2> p = moved(a, t * dir);
    double wall = kInf;
    for (const Vec2& v : p)
      wall = std::min({wall, v.x - in.min_x, in.max_x - v.x, v.z - in.min_z, in.max_z - v.z});
    if (wall < -1e-12) return false;
    if (clip_area(p, b) > 1e-16) return false;
    clearance = std::min(std::max(wall, 0.0), polygon_distance(p, b));
    return true;
  };
  double last_good = 0, clearance = 0;
  REQUIRE(state(0, clearance));
  for (long k = 1;; ++k) {
    // skip samples strictly inside the clearance of the last good one
    const long skip = static_cast<long>(std::floor((last_good + clearance) / h)) - 1;
    if (skip > k) k = skip;
    const double t = std::min(k * h, distance);
    if (!state(t, clearance)) return {last_good, t};
    last_good = t;
    if (t >= distance) return {distance, distance};
  }
}

}  // namespace

// random convex pushers aimed (roughly) at a random convex target: the swept push distance
// agrees with 1e-5 m stepping within one step; grazing passes are the only allowed misses
TEST_CASE("push: swept distance agrees with a small-step reference", "[push][reference]") {
  const double h = 1e-5;
  int hits = 0, walls = 0, completed = 0, grazes = 0;
  const int trials = 400;
  for (int trial = 0; trial < trials; ++trial) {
    Rng rng(stream_key(2024, {static_cast<uint64_t>(trial)}));
    Scene scene;
    const std::vector<Vec2> pa = random_convex(rng, rng.uniform(0.01, 0.05));
    const std::vector<Vec2> pb = random_convex(rng, rng.uniform(0.002, 0.05));
    scene.model.add_object(ObjectKind::kCuboid, pa, 0.1, {1, 2, 3});
    scene.model.add_object(ObjectKind::kTarget, pb, 0.07, {30, 200, 60});
    scene.model.target_contact = SceneModel::TargetContact::kStops;  // b is the obstacle
    scene.state.x = {-0.15, rng.uniform(0.0, 0.15)};
    scene.state.z = {rng.uniform(0.1, 0.3), rng.uniform(0.1, 0.46)};
    scene.state.yaw = {0, 0};
    // aim from a's centre at b's centre, jittered; a third of the pushes are lateral
    const double aim =
        std::atan2(scene.state.z[1] - scene.state.z[0], scene.state.x[1] - scene.state.x[0]);
    const double angle = trial % 3 == 0 ? 0.0 : aim + rng.uniform(-0.25, 0.25);
    const Vec2 dir{std::cos(angle), std::sin(angle)};
    const double distance = rng.uniform(0.05, 0.6);
    try {
      validate_scene(scene);
    } catch (const Error&) {
      continue;  // overlapping or outside at the start: draw another
    }
    const std::vector<Vec2> wa = world_footprint(scene.model, scene.state, 0);
    const std::vector<Vec2> wb = world_footprint(scene.model, scene.state, 1);
    const Bracket ref = stepped_push(wa, wb, shelf_interior(scene.model.shelf), dir, distance, h);

    SceneState s = scene.state;
    const PushResult r = push_object(scene.model, s, 0, dir, distance);
    INFO("trial " << trial << " ref [" << ref.lo << ", " << ref.hi << "] engine " << r.moved);
    // never beyond the first overlapping (or outside) sample: no tunnelling
    CHECK(r.moved <= ref.hi + 1e-9);
    if (r.moved < ref.lo - 1e-9) {
      // the engine stopped before the reference saw any overlap: only allowed for a graze,
      // where the true contact lasts less than a step; the stop must be a real contact
      CHECK(r.stop == PushResult::Stop::kTarget);
      CHECK(polygon_distance(world_footprint(scene.model, s, 0), wb) < 1e-8);
      ++grazes;
    }
    if (r.stop == PushResult::Stop::kTarget) ++hits;
    if (r.stop == PushResult::Stop::kWall) ++walls;
    if (r.stop == PushResult::Stop::kCompleted) ++completed;
    CHECK(s.x[1] == scene.state.x[1]);
    CHECK(s.z[1] == scene.state.z[1]);
  }
  INFO("hits " << hits << " walls " << walls << " completed " << completed << " grazes " << grazes);
  // the draw exercises both kinds of stop, and grazes stay rare
  CHECK(hits > trials / 5);
  CHECK(walls > 10);
  CHECK(completed > 10);
  CHECK(grazes <= trials / 50);
}

// invariant: on generated scenes, random 2D pushes keep every object inside the shelf and
// apart, never travel further than asked, and move the target only when carried (never under
// target_contact stops, the odd seeds)
TEST_CASE("push: random pushes on generated scenes keep the scene valid", "[push]") {
  for (uint64_t seed = 0; seed < 12; ++seed) {
    GeneratorConfig config;
    const bool stops = seed % 2 == 1;
    if (stops) config.target_contact = SceneModel::TargetContact::kStops;
    config.occluders = 2 + 2 * static_cast<int>(seed % 4);
    config.random_yaw = seed % 2 == 1;
    const Scene scene = generate_scene(config, seed);
    SceneState s = scene.state;
    Rng rng(stream_key(seed, {7}));
    for (int step = 0; step < 20; ++step) {
      const int n = static_cast<int>(scene.model.object_count());
      int i = static_cast<int>(rng.uniform_int(0, n - 1));
      if (i == scene.model.target) i = (i + 1) % n;
      const double a = step % 2 ? rng.uniform(0, 2 * M_PI) : (rng.uniform() < 0.5 ? 0 : M_PI);
      const Vec2 dir{std::cos(a), std::sin(a)};
      const double distance = rng.uniform(0, 0.3);
      const SceneState before = s;
      const PushResult r = push_object(scene.model, s, i, dir, distance);
      INFO("seed " << seed << " step " << step);
      CHECK(r.moved >= 0);
      CHECK(r.moved <= distance + 1e-15);
      check_displacement(before, s, i, dir, r);
      const int t = scene.model.target;
      const bool carried_target =
          std::find(r.carried.begin(), r.carried.end(), t) != r.carried.end();
      if (stops) CHECK_FALSE(carried_target);
      if (!carried_target) {
        CHECK(s.x[t] == before.x[t]);
        CHECK(s.z[t] == before.z[t]);
      }
      // objects not carried keep their pose
      for (int j = 0; j < n; ++j)
        if (std::find(r.carried.begin(), r.carried.end(), j) == r.carried.end()) {
          CHECK(s.x[j] == before.x[j]);
          CHECK(s.z[j] == before.z[j]);
        }
      CHECK_NOTHROW(validate_scene({scene.model, s}));
    }
  }
}
