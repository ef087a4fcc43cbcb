// 2D polygon geometry and ray/prism clipping against hand-computed values.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "laxray/base/geometry.hpp"
#include "laxray/engine/scene.hpp"

using namespace laxray;

namespace {

// Catch's default Approx allows a relative 1e-5: far too loose for hand-computed values
inline Approx near(double v) {
  return Approx(v).epsilon(1e-12);
}

PolygonView view(const std::vector<Vec2>& p) {
  return {p.data(), p.size()};
}

// axis-aligned box [x0, x1] x [z0, z1], counter-clockwise
std::vector<Vec2> box(double x0, double z0, double x1, double z1) {
  return {{x0, z0}, {x1, z0}, {x1, z1}, {x0, z1}};
}

// a square turned by 45 degrees: vertices at distance r from (cx, cz) on the axes
std::vector<Vec2> diamond(double cx, double cz, double r) {
  return {{cx + r, cz}, {cx, cz + r}, {cx - r, cz}, {cx, cz - r}};
}

std::vector<Vec2> translated(std::vector<Vec2> p, Vec2 d) {
  for (Vec2& v : p) v = v + d;
  return p;
}

}  // namespace

// signed area: CCW positive, CW negative, shoelace values checked by hand
TEST_CASE("polygon_area of hand-computed shapes", "[geometry]") {
  CHECK(polygon_area(view(box(0, 0, 1, 1))) == near(1.0));
  CHECK(polygon_area(view(box(-0.1, 0.2, 0.3, 0.25))) == near(0.4 * 0.05));
  std::vector<Vec2> cw = box(0, 0, 2, 3);
  std::reverse(cw.begin(), cw.end());
  CHECK(polygon_area(view(cw)) == near(-6.0));
  // right triangle with legs 3 and 4
  const std::vector<Vec2> tri = {{0, 0}, {3, 0}, {0, 4}};
  CHECK(polygon_area(view(tri)) == near(6.0));
  // regular n-gon of circumradius r: n/2 r^2 sin(2 pi / n)
  const std::vector<Vec2> gon16 = regular_polygon_footprint(0.05, 16);
  CHECK(polygon_area(view(gon16)) == near(8 * 0.05 * 0.05 * std::sin(2 * M_PI / 16)));
  CHECK(polygon_area(view(box_footprint(0.2, 0.1))) == near(0.02));
  CHECK(polygon_area(view(diamond(3, -2, 1))) == near(2.0));
}

// strict convexity with counter-clockwise order; degenerate inputs are rejected
TEST_CASE("polygon_is_convex_ccw", "[geometry]") {
  CHECK(polygon_is_convex_ccw(view(box(0, 0, 1, 1))));
  CHECK(polygon_is_convex_ccw(view(diamond(0, 0, 1))));
  CHECK(polygon_is_convex_ccw(view(regular_polygon_footprint(0.03, 64))));
  CHECK(polygon_is_convex_ccw(view(box_footprint(0.07, 0.07))));
  // clockwise
  std::vector<Vec2> cw = box(0, 0, 1, 1);
  std::reverse(cw.begin(), cw.end());
  CHECK_FALSE(polygon_is_convex_ccw(view(cw)));
  // a reflex vertex (arrow head)
  const std::vector<Vec2> arrow = {{0, 0}, {1, 0.5}, {0, 1}, {0.3, 0.5}};
  CHECK_FALSE(polygon_is_convex_ccw(view(arrow)));
  // a collinear vertex in the middle of an edge is not strictly convex
  const std::vector<Vec2> collinear = {{0, 0}, {0.5, 0}, {1, 0}, {1, 1}, {0, 1}};
  CHECK_FALSE(polygon_is_convex_ccw(view(collinear)));
  // too few vertices, and a self-intersecting bow tie
  const std::vector<Vec2> two = {{0, 0}, {1, 0}};
  CHECK_FALSE(polygon_is_convex_ccw(view(two)));
  const std::vector<Vec2> bowtie = {{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  CHECK_FALSE(polygon_is_convex_ccw(view(bowtie)));
  // a pentagram winds twice: every turn is a left turn, but it is not convex
  std::vector<Vec2> star;
  for (int k = 0; k < 5; ++k) {
    const double a = 2 * M_PI * (2 * k) / 5;
    star.push_back({std::cos(a), std::sin(a)});
  }
  CHECK_FALSE(polygon_is_convex_ccw(view(star)));
}

// separation is the gap for axis-aligned boxes, minus the penetration when they overlap
TEST_CASE("polygons_overlap and polygons_separation of boxes", "[geometry]") {
  const auto a = box(0, 0, 1, 1);
  CHECK(polygons_separation(view(a), view(box(3, 0, 4, 1))) == near(2.0));
  CHECK(polygons_separation(view(a), view(box(0, 1.5, 1, 2))) == near(0.5));
  CHECK(polygons_separation(view(a), view(box(0.75, 0.25, 2, 0.5))) == near(-0.25));
  CHECK_FALSE(polygons_overlap(view(a), view(box(3, 0, 4, 1))));
  CHECK(polygons_overlap(view(a), view(box(0.75, 0.25, 2, 0.5))));
  // touching faces and touching corners do not overlap
  CHECK_FALSE(polygons_overlap(view(a), view(box(1, 0, 2, 1))));
  CHECK_FALSE(polygons_overlap(view(a), view(box(1, 1, 2, 2))));
  CHECK(polygons_separation(view(a), view(box(1, 0, 2, 1))) == near(0.0).margin(1e-15));
  // one inside the other
  CHECK(polygons_overlap(view(a), view(box(0.4, 0.4, 0.6, 0.6))));
  // diamond vs box: the diamond's corner (1, 0) is 0.5 from the face x = 1.5; the diamond's
  // slanted axes overlap the box, so the best axis is x
  CHECK(polygons_separation(view(diamond(0, 0, 1)), view(box(1.5, -1, 2.5, 1))) == near(0.5));
  // a penetration of 1e-6 is an overlap, one below the tolerance is not
  CHECK(polygons_overlap(view(a), view(box(1 - 1e-6, 0, 2, 1))));
  CHECK_FALSE(polygons_overlap(view(a), view(box(1 - 1e-10, 0, 2, 1))));
}

TEST_CASE("polygon_bounds", "[geometry]") {
  const Box2 b = polygon_bounds(view(diamond(1, 2, 0.5)));
  CHECK(b.min_x == 0.5);
  CHECK(b.max_x == 1.5);
  CHECK(b.min_z == 1.5);
  CHECK(b.max_z == 2.5);
}

// Time of impact: the mover stops within the 1e-9 tolerance before contact, so comparisons
// use a 1e-8 margin.
TEST_CASE("sweep_time_of_impact: boxes in a row", "[geometry][sweep]") {
  const auto a = box(0, 0, 1, 1);
  const auto b = box(3, 0, 4, 1);
  CHECK(sweep_time_of_impact(view(a), view(b), {1, 0}, 10) == near(2.0).margin(1e-8));
  // never reaches b within t_max
  CHECK(sweep_time_of_impact(view(a), view(b), {1, 0}, 1.5) == kInf);
  // exactly reaching at t_max counts
  CHECK(sweep_time_of_impact(view(a), view(b), {1, 0}, 2.0) == near(2.0).margin(1e-8));
  // moving away
  CHECK(sweep_time_of_impact(view(a), view(b), {-1, 0}, 10) == kInf);
  // b behind a, a moving towards it along -x
  CHECK(sweep_time_of_impact(view(b), view(a), {-1, 0}, 10) == near(2.0).margin(1e-8));
  // partial overlap in z still collides
  CHECK(sweep_time_of_impact(view(a), view(box(3, 0.9, 4, 5)), {1, 0}, 10) ==
        near(2.0).margin(1e-8));
  // no overlap in z: passes beside it
  CHECK(sweep_time_of_impact(view(a), view(box(3, 1.1, 4, 5)), {1, 0}, 10) == kInf);
  // the result never puts a inside b
  const double t = sweep_time_of_impact(view(a), view(b), {1, 0}, 10);
  CHECK(t <= 2.0);
  CHECK_FALSE(polygons_overlap(view(translated(a, {t, 0})), view(b)));
}

TEST_CASE("sweep_time_of_impact: approaching at an angle", "[geometry][sweep]") {
  const auto a = box(0, 0, 1, 1);
  const double r = 1 / std::sqrt(2.0);
  // b = [3, 4] x [2, 3] along (1, 1)/sqrt2: x contact at 2 sqrt2 (z already overlaps from sqrt2)
  CHECK(sweep_time_of_impact(view(a), view(box(3, 2, 4, 3)), {r, r}, 10) ==
        near(2 * std::sqrt(2.0)).margin(1e-8));
  // b = [3, 4] x [4.5, 5.5]: x overlaps for t in [2 sqrt2, 4 sqrt2], z from 3.5 sqrt2 on: the
  // hit is at 3.5 sqrt2
  CHECK(sweep_time_of_impact(view(a), view(box(3, 4.5, 4, 5.5)), {r, r}, 10) ==
        near(3.5 * std::sqrt(2.0)).margin(1e-8));
  // b = [3, 4] x [5.5, 6.5]: z contact needs t >= 4.5 sqrt2 but x has passed at 4 sqrt2: miss
  CHECK(sweep_time_of_impact(view(a), view(box(3, 5.5, 4, 6.5)), {r, r}, 100) == kInf);
  // direction (0.8, 0.6): x contact with b = [3, 4] x [0, 1] at t = 2.5, but by then a's z
  // range is [1.5, 2.5], above b (z overlap ended at t = 1/0.6): miss
  CHECK(sweep_time_of_impact(view(a), view(box(3, 0, 4, 1)), {0.8, 0.6}, 100) == kInf);
  // with b taller, [3, 4] x [0, 3]: hit at 2.5
  CHECK(sweep_time_of_impact(view(a), view(box(3, 0, 4, 3)), {0.8, 0.6}, 100) ==
        near(2.5).margin(1e-8));
  // diamond corner hitting a box face: (1, 0) reaches x = 2 at t = 1
  CHECK(sweep_time_of_impact(view(diamond(0, 0, 1)), view(box(2, -0.5, 3, 0.5)), {1, 0}, 10) ==
        near(1.0).margin(1e-8));
  // diamond edge x + z = 1 + t against the other diamond's edge x + z = 2.5: t = 1.5
  CHECK(sweep_time_of_impact(view(diamond(0, 0, 1)), view(diamond(3, 0.5, 1)), {1, 0}, 10) ==
        near(1.5).margin(1e-8));
  // corner to corner along the diagonal: (1, 1) meets (2, 2) after sqrt2
  CHECK(sweep_time_of_impact(view(a), view(box(2, 2, 3, 3)), {r, r}, 10) ==
        near(std::sqrt(2.0)).margin(1e-8));
}

TEST_CASE("sweep_time_of_impact: touching polygons", "[geometry][sweep]") {
  const auto a = box(0, 0, 1, 1);
  const auto b = box(1, 0, 2, 1);  // touches a along x = 1
  // moving into the touching face: contact now
  CHECK(sweep_time_of_impact(view(a), view(b), {1, 0}, 1) == 0.0);
  // moving apart from touching
  CHECK(sweep_time_of_impact(view(a), view(b), {-1, 0}, 1) == kInf);
  CHECK(sweep_time_of_impact(view(a), view(b), {-0.6, 0.8}, 1) == kInf);
  // sliding along the touching face, both ways, including past the end of b
  CHECK(sweep_time_of_impact(view(a), view(b), {0, 1}, 5) == kInf);
  CHECK(sweep_time_of_impact(view(a), view(b), {0, -1}, 5) == kInf);
  CHECK(sweep_time_of_impact(view(a), view(box(1, 0.5, 2, 1.5)), {0, 1}, 5) == kInf);
  // sliding along a slanted touching face: diamonds sharing the edge x + z = 1
  const double r = 1 / std::sqrt(2.0);
  const auto d0 = diamond(0, 0, 1), d1 = diamond(1, 1, 1);
  CHECK(sweep_time_of_impact(view(d0), view(d1), {r, -r}, 5) == kInf);
  CHECK(sweep_time_of_impact(view(d0), view(d1), {-r, r}, 5) == kInf);
  CHECK(sweep_time_of_impact(view(d0), view(d1), {r, r}, 5) == 0.0);
  CHECK(sweep_time_of_impact(view(d0), view(d1), {-r, -r}, 5) == kInf);
  // already overlapping and moving further in: contact at 0
  CHECK(sweep_time_of_impact(view(a), view(box(0.5, 0, 2, 1)), {1, 0}, 1) == 0.0);
}

// ray/prism entry: footprint [-0.1, 0.1] x [0.3, 0.5], height 0.2
TEST_CASE("ray_prism_entry against hand-computed values", "[geometry][ray]") {
  const auto fp = box(-0.1, 0.3, 0.1, 0.5);
  const Prism p = make_prism(view(fp), 0.2);
  REQUIRE(p.sides == 4);
  CHECK(p.height == 0.2);

  // straight ahead from the camera position: front face z = 0.3, t = 0.75
  {
    const double o[3] = {0, 0.1, -0.45}, d[3] = {0, 0, 1};
    CHECK(ray_prism_entry(p, o, d) == near(0.75));
  }
  // slanted down onto the top cap: the front face is passed above (y = 0.2125 at z = 0.3),
  // the cap y = 0.2 is met at t = 0.8 (z = 0.35)
  {
    const double o[3] = {0, 0.4, -0.45}, d[3] = {0, -0.25, 1};
    CHECK(ray_prism_entry(p, o, d) == near(0.8));
  }
  // slanted too little: passes over the whole prism
  {
    const double o[3] = {0, 0.4, -0.45}, d[3] = {0, -0.2, 1};
    CHECK(ray_prism_entry(p, o, d) == kInf);
  }
  // from the side: face x = -0.1 at t = 0.4
  {
    const double o[3] = {-0.5, 0.1, 0.4}, d[3] = {1, 0, 0};
    CHECK(ray_prism_entry(p, o, d) == near(0.4));
  }
  // an unnormalised direction: t scales by 1 / |d|
  {
    const double o[3] = {-0.5, 0.1, 0.4}, d[3] = {2, 0, 0};
    CHECK(ray_prism_entry(p, o, d) == near(0.2));
  }
  // slanted in x: x = 0.5 t reaches 0.1 at t = 0.2 while z = -0.45 + t is before the face; the
  // front face z = 0.3 at t = 0.75 has x = 0.375, outside: miss
  {
    const double o[3] = {0, 0.1, -0.45}, d[3] = {0.5, 0, 1};
    CHECK(ray_prism_entry(p, o, d) == kInf);
  }
  // x = 0.1 t at the front face: 0.075, inside: t = 0.75
  {
    const double o[3] = {0, 0.1, -0.45}, d[3] = {0.1, 0, 1};
    CHECK(ray_prism_entry(p, o, d) == near(0.75));
  }
  // pointing away, and parallel outside the slab
  {
    const double o[3] = {0, 0.1, -0.45}, d[3] = {0, 0, -1};
    CHECK(ray_prism_entry(p, o, d) == kInf);
    const double o2[3] = {0, 0.3, -0.45}, d2[3] = {0, 0, 1};
    CHECK(ray_prism_entry(p, o2, d2) == kInf);
  }
  // from below through the floor cap: y = 0 at t = 0.5
  {
    const double o[3] = {0, -0.5, 0.4}, d[3] = {0, 1, 0};
    CHECK(ray_prism_entry(p, o, d) == near(0.5));
  }
  // origin inside: entry at 0
  {
    const double o[3] = {0, 0.1, 0.4}, d[3] = {0, 0, 1};
    CHECK(ray_prism_entry(p, o, d) == 0.0);
  }
}

// a 16-gon of circumradius r has a face towards -z at the apothem r cos(pi/16)
TEST_CASE("ray_prism_entry on a regular 16-gon", "[geometry][ray]") {
  const double r = 0.05;
  std::vector<Vec2> fp = regular_polygon_footprint(r, 16);
  for (Vec2& v : fp) v.z += 0.3;
  const Prism p = make_prism(view(fp), 0.15);
  REQUIRE(p.sides == 16);
  const double o[3] = {0, 0.1, -1}, d[3] = {0, 0, 1};
  CHECK(ray_prism_entry(p, o, d) == near(1.3 - r * std::cos(M_PI / 16)));
  // from the right, along -x: the face towards +x at the same apothem
  const double o2[3] = {1, 0.1, 0.3}, d2[3] = {-1, 0, 0};
  CHECK(ray_prism_entry(p, o2, d2) == near(1 - r * std::cos(M_PI / 16)));
  // a ray passing at 1.01 r misses
  const double o3[3] = {1.01 * r, 0.1, -1};
  CHECK(ray_prism_entry(p, o3, d) == kInf);
}
