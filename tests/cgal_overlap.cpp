// The engine's fast separating-axis geometry against CGAL's exact (Epeck) polygon predicates on
// thousands of random convex pairs. CGAL lives in this one translation unit only.
#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/convex_hull_2.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <iterator>
#include <vector>

#include "laxray/base/geometry.hpp"
#include "laxray/base/rng.hpp"

using namespace laxray;

namespace {

using K = CGAL::Exact_predicates_exact_constructions_kernel;
using Point = K::Point_2;
using Polygon = CGAL::Polygon_2<K>;
using PolygonWithHoles = CGAL::Polygon_with_holes_2<K>;

PolygonView view(const std::vector<Vec2>& p) {
  return {p.data(), p.size()};
}

Polygon to_cgal(const std::vector<Vec2>& p) {
  Polygon out;
  for (const Vec2& v : p) out.push_back(Point(v.x, v.z));
  return out;
}

std::vector<Vec2> translated(const std::vector<Vec2>& p, Vec2 d) {
  std::vector<Vec2> out = p;
  for (Vec2& v : out) v = v + d;
  return out;
}

// a random convex polygon of 3..16 vertices: CGAL's hull of random points around the origin
// (doubles in, the same doubles out); near-degenerate hulls the engine calls non-convex in
// floating point are redrawn
std::vector<Vec2> random_convex(Rng& rng, double radius, int& redrawn) {
  for (;;) {
    const int n = static_cast<int>(rng.uniform_int(3, 16));
    std::vector<Point> pts, hull;
    for (int k = 0; k < n; ++k) {
      const double a = rng.uniform(0, 2 * M_PI), r = radius * rng.uniform(0.3, 1.0);
      pts.push_back(Point(r * std::cos(a), r * std::sin(a)));
    }
    CGAL::convex_hull_2(pts.begin(), pts.end(), std::back_inserter(hull));
    std::vector<Vec2> out;
    for (const Point& p : hull) out.push_back({CGAL::to_double(p.x()), CGAL::to_double(p.y())});
    if (out.size() >= 3 && polygon_is_convex_ccw(view(out))) return out;
    ++redrawn;
  }
}

enum class Relation { kDisjoint, kTouching, kOverlapping };

// exact relation of the closed polygons: apart, sharing only boundary points, or interiors
// overlapping (positive intersection area); also the overlap's area and diameter
struct Contact {
  Relation relation = Relation::kDisjoint;
  double area = 0, diameter = 0;
};
Contact contact(const Polygon& a, const Polygon& b) {
  Contact c;
  if (!CGAL::do_intersect(a, b)) return c;
  std::vector<PolygonWithHoles> parts;
  CGAL::intersection(a, b, std::back_inserter(parts));
  K::FT area = 0;
  std::vector<Point> pts;
  for (const PolygonWithHoles& p : parts) {
    area += p.outer_boundary().area();
    for (auto h = p.holes_begin(); h != p.holes_end(); ++h) area += h->area();  // holes are CW
    pts.insert(pts.end(), p.outer_boundary().vertices_begin(), p.outer_boundary().vertices_end());
  }
  c.relation = area > 0 ? Relation::kOverlapping : Relation::kTouching;
  c.area = CGAL::to_double(area);
  for (const Point& p : pts)
    for (const Point& q : pts)
      c.diameter = std::max(c.diameter, std::sqrt(CGAL::to_double(CGAL::squared_distance(p, q))));
  return c;
}
Relation relation(const Polygon& a, const Polygon& b) {
  return contact(a, b).relation;
}

// exact Euclidean distance between disjoint convex polygons (closest vertex-edge pair)
double exact_distance(const Polygon& a, const Polygon& b) {
  K::FT best = -1;
  auto scan = [&](const Polygon& p, const Polygon& q) {
    for (auto v = p.vertices_begin(); v != p.vertices_end(); ++v)
      for (auto e = q.edges_begin(); e != q.edges_end(); ++e) {
        const K::FT d = CGAL::squared_distance(*v, *e);
        if (best < 0 || d < best) best = d;
      }
  };
  scan(a, b);
  scan(b, a);
  return std::sqrt(CGAL::to_double(best));
}

// The engine calls penetrations up to its 1e-9 tolerance "touching". A band above that is left
// uncompared, measured without the engine: the penetration depth of convex polygons is at least
// the minimum width of their intersection C, and area(C) <= width(C) * diameter(C).
constexpr double kBand = 1e-8;

}  // namespace

// 3000 pairs: a third placed at random, two thirds placed near touching (just apart or just
// overlapping along a random direction, from 1e-4 down to 1e-9 m), compared with CGAL
TEST_CASE("cgal: polygons_overlap and polygons_separation agree with exact predicates",
          "[cgal][geometry]") {
  int redrawn = 0, disjoint = 0, touching = 0, overlapping = 0, banded = 0;
  const int pairs = 3000;
  for (int i = 0; i < pairs; ++i) {
    Rng rng(stream_key(99, {static_cast<uint64_t>(i)}));
    const double ra = rng.uniform(0.01, 0.1), rb = rng.uniform(0.005, 0.1);
    const std::vector<Vec2> a = random_convex(rng, ra, redrawn);
    const std::vector<Vec2> b0 = random_convex(rng, rb, redrawn);
    Vec2 offset;
    if (i % 3 == 0) {
      offset = {rng.uniform(-1.5, 1.5) * (ra + rb), rng.uniform(-1.5, 1.5) * (ra + rb)};
    } else {
      // slide b from far away towards a until contact, then stop a hair before or after
      const double angle = rng.uniform(0, 2 * M_PI);
      const Vec2 d{std::cos(angle), std::sin(angle)};
      const Vec2 far = (3 * (ra + rb)) * d;
      const double t = sweep_time_of_impact(view(translated(b0, far)), view(a), -1.0 * d, 10);
      if (t == kInf) continue;  // off-centre shapes that pass each other
      const double deltas[] = {1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 3e-9};
      const double delta = deltas[rng.uniform_int(0, 5)] * (rng.uniform() < 0.5 ? -1 : 1);
      offset = far - (t + delta) * d;
    }
    const std::vector<Vec2> b = translated(b0, offset);
    const Polygon ca = to_cgal(a), cb = to_cgal(b);
    const Contact exact = contact(ca, cb);
    const Relation rel = exact.relation;
    const bool engine = polygons_overlap(view(a), view(b));
    const double sep = polygons_separation(view(a), view(b));
    INFO("pair " << i << " separation " << sep);
    switch (rel) {
      case Relation::kDisjoint:
        ++disjoint;
        CHECK_FALSE(engine);
        CHECK(sep > -1e-15);
        // the best axis gap never exceeds the true distance
        CHECK(sep <= exact_distance(ca, cb) + 1e-15);
        break;
      case Relation::kTouching:
        ++touching;
        CHECK_FALSE(engine);
        CHECK(std::abs(sep) < 1e-12);
        break;
      case Relation::kOverlapping:
        ++overlapping;
        CHECK(sep < 1e-15);
        if (exact.area / exact.diameter > kBand) {
          CHECK(engine);  // penetration certainly above the band
          CHECK(-sep >= exact.area / exact.diameter - 1e-15);
        } else {
          ++banded;  // maybe inside the tolerance band: either answer is allowed
        }
        break;
    }
    // the result does not depend on the argument order
    CHECK(polygons_overlap(view(b), view(a)) == engine);
    CHECK(polygons_separation(view(b), view(a)) == Approx(sep).epsilon(0).margin(1e-15));
  }
  INFO("disjoint " << disjoint << " touching " << touching << " overlapping " << overlapping
                   << " banded " << banded << " redrawn " << redrawn);
  // both outcomes are well represented, and the band holds few pairs besides the deliberate
  // near-tolerance ones
  CHECK(disjoint > pairs / 4);
  CHECK(overlapping > pairs / 4);
  CHECK(banded > 0);
  CHECK(banded < pairs / 5);
  CHECK(redrawn < pairs / 20);
}

// exact boundary contact: boxes sharing an edge or a corner, and polygons reflected through a
// shared vertex, touch without overlapping
TEST_CASE("cgal: touching polygons do not overlap", "[cgal][geometry]") {
  int redrawn = 0;
  for (int i = 0; i < 300; ++i) {
    Rng rng(stream_key(7, {static_cast<uint64_t>(i)}));
    const double x0 = rng.uniform(-0.2, 0.2), z0 = rng.uniform(0, 0.5);
    const double w = rng.uniform(0.01, 0.1), h = rng.uniform(0.01, 0.1);
    const std::vector<Vec2> a = {{x0, z0}, {x0 + w, z0}, {x0 + w, z0 + h}, {x0, z0 + h}};
    const double x1 = x0 + w, w2 = rng.uniform(0.01, 0.1);
    const double zb = rng.uniform(z0 - 0.05, z0 + h), zt = i % 2 ? z0 + h : zb + 0.05;
    const double top = std::max(zt, zb + 0.001);
    const std::vector<Vec2> edge = {{x1, zb}, {x1 + w2, zb}, {x1 + w2, top}, {x1, top}};
    const std::vector<Vec2> corner = {
        {x1, z0 + h}, {x1 + w2, z0 + h}, {x1 + w2, z0 + h + 0.02}, {x1, z0 + h + 0.02}};
    for (const auto* b : {&edge, &corner}) {
      const Relation rel = relation(to_cgal(a), to_cgal(*b));
      CHECK(rel != Relation::kOverlapping);
      CHECK_FALSE(polygons_overlap(view(a), view(*b)));
    }
    // reflect a random convex polygon through one of its vertices: they share that vertex only
    const std::vector<Vec2> p = random_convex(rng, 0.05, redrawn);
    const Vec2 v = p[rng.uniform_int(0, static_cast<int64_t>(p.size()) - 1)];
    std::vector<Vec2> q;
    for (const Vec2& u : p) q.push_back(2.0 * v - u);
    const Relation rel = relation(to_cgal(p), to_cgal(q));
    CHECK(rel != Relation::kOverlapping);
    CHECK_FALSE(polygons_overlap(view(p), view(q)));
  }
}

// area and convexity of the random polygons agree with CGAL's exact values
TEST_CASE("cgal: polygon_area agrees with the exact area", "[cgal][geometry]") {
  int redrawn = 0;
  for (int i = 0; i < 1000; ++i) {
    Rng rng(stream_key(5, {static_cast<uint64_t>(i)}));
    const std::vector<Vec2> p = random_convex(rng, rng.uniform(0.005, 0.2), redrawn);
    const Polygon c = to_cgal(p);
    REQUIRE(c.is_convex());
    REQUIRE(c.orientation() == CGAL::COUNTERCLOCKWISE);
    CHECK(polygon_area(view(p)) == Approx(CGAL::to_double(c.area())).epsilon(1e-12));
  }
  CHECK(redrawn < 50);
}

// the swept time of impact against exact predicates: just before it the polygons are apart,
// just after it their interiors overlap (unless the pass is a graze shorter than that)
TEST_CASE("cgal: sweep_time_of_impact brackets the exact contact", "[cgal][geometry][sweep]") {
  int redrawn = 0, hits = 0, grazes = 0;
  const int trials = 1000;
  for (int i = 0; i < trials; ++i) {
    Rng rng(stream_key(11, {static_cast<uint64_t>(i)}));
    const double ra = rng.uniform(0.01, 0.08), rb = rng.uniform(0.005, 0.08);
    const std::vector<Vec2> a = random_convex(rng, ra, redrawn);
    const double place = rng.uniform(0, 2 * M_PI);
    const std::vector<Vec2> b =
        translated(random_convex(rng, rb, redrawn),
                   {3 * (ra + rb) * std::cos(place), 3 * (ra + rb) * std::sin(place)});
    const double aim = place + rng.uniform(-0.4, 0.4);
    const Vec2 d{std::cos(aim), std::sin(aim)};
    const double t = sweep_time_of_impact(view(a), view(b), d, 1.0);
    if (t == kInf) continue;
    ++hits;
    INFO("trial " << i << " t " << t);
    // before the reported contact: never touching (no early stop by more than 1e-7)
    CHECK(relation(to_cgal(translated(a, (t - 1e-7) * d)), to_cgal(b)) == Relation::kDisjoint);
    // at it: not overlapping (the mover stops short, never inside)
    CHECK(relation(to_cgal(translated(a, t * d)), to_cgal(b)) != Relation::kOverlapping);
    // shortly after: overlapping, unless the whole contact is a graze
    if (relation(to_cgal(translated(a, (t + 1e-6) * d)), to_cgal(b)) != Relation::kOverlapping)
      ++grazes;
  }
  CHECK(hits > trials / 2);
  CHECK(grazes <= trials / 100);
}
