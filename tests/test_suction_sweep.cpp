// The suction tool's swept volume and the seen-free test (docs/stacked.md, "Suction
// pick-and-place"): a ray's span through a prism, the convex hull, the three prisms of a
// pick-and-place hand-computed, seen_free against the observed surface, and the picked object's
// own body counted free for its own move (never past it).
#include <catch2/catch.hpp>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/suction.hpp"
#include "laxray/engine/env.hpp"
#include "laxray/engine/pick_place.hpp"
#include "tests/suction_scenes.hpp"

using namespace laxray;
using Catch::Matchers::WithinAbs;
using laxray::test::Builder;
using laxray::test::label_of;
using laxray::test::stacked_camera;
using laxray::test::stacked_scene;
using Outcome = PickPlaceResult::Outcome;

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
