#pragma once
// 2D convex-polygon geometry in the shelf floor plane (x lateral, z depth) and ray/prism
// intersection. This is the hot-path geometry: pushes, the renderer's target mask and the
// occupancy oracle all use it. Polygons are counter-clockwise when seen from above (+y).
#include <cstddef>
#include <limits>
#include <vector>

namespace laxray {

struct Vec2 {
  double x = 0, z = 0;
};
inline Vec2 operator+(Vec2 a, Vec2 b) {
  return {a.x + b.x, a.z + b.z};
}
inline Vec2 operator-(Vec2 a, Vec2 b) {
  return {a.x - b.x, a.z - b.z};
}
inline Vec2 operator*(double s, Vec2 a) {
  return {s * a.x, s * a.z};
}
inline double dot(Vec2 a, Vec2 b) {
  return a.x * b.x + a.z * b.z;
}
inline double cross(Vec2 a, Vec2 b) {
  return a.x * b.z - a.z * b.x;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// a view on n vertices stored contiguously (the scene's flat footprint arrays)
struct PolygonView {
  const Vec2* v = nullptr;
  size_t n = 0;
};

// signed area; positive for counter-clockwise polygons
double polygon_area(PolygonView p);
// true when p is strictly convex and counter-clockwise (seen from +y, with x right, z away)
bool polygon_is_convex_ccw(PolygonView p);

// separating-axis test: true when the interiors overlap by more than `tolerance` along every
// axis (touching polygons do not overlap)
bool polygons_overlap(PolygonView a, PolygonView b, double tolerance = 1e-9);
// every vertex of `inner` lies inside the convex CCW polygon `outer` (or within `tolerance` of
// it): the stacking rule's footprint-within-the-support's-top-face test
bool polygon_within(PolygonView inner, PolygonView outer, double tolerance = 1e-9);
// smallest gap between the polygons along the best separating axis (negative when overlapping:
// then minus the penetration depth); a cheap clearance measure, exact for axis-aligned boxes
double polygons_separation(PolygonView a, PolygonView b);

// exact time of impact when polygon a translates by t*dir (t in [0, t_max]) towards a static
// b: the smallest t at which they touch, or kInf when they never do within t_max. Polygons that
// already touch and move towards each other return 0; ones moving apart return kInf.
double sweep_time_of_impact(PolygonView a, PolygonView b, Vec2 dir, double t_max,
                            double tolerance = 1e-9);
// exact time at which polygon `inner`, translating by t*dir (t in [0, t_max]), first reaches the
// boundary of the convex CCW polygon `outer` it lies within and would leave it (a stacked
// object sliding on its support's top face, up to its edge): the smallest t at which a vertex
// of `inner` meets an edge of `outer` it moves across, or kInf when that is beyond t_max. A
// vertex already on (or within rounding outside) an edge it moves across gives 0.
double containment_time_of_impact(PolygonView inner, PolygonView outer, Vec2 dir, double t_max);

// Shapes of the paper's object families (CCW, centred on the origin): a size_x x size_z box, and
// a regular n-gon (a cylinder's cross-section) with its vertices on the circle of `radius`.
std::vector<Vec2> box_footprint(double size_x, double size_z);
std::vector<Vec2> regular_polygon_footprint(double radius, int sides);

// a footprint placed at (x, z) and turned by yaw (rad, positive turns +x towards +z)
inline Vec2 place_point(Vec2 p, double x, double z, double cos_yaw, double sin_yaw) {
  return {x + cos_yaw * p.x - sin_yaw * p.z, z + sin_yaw * p.x + cos_yaw * p.z};
}
std::vector<Vec2> place_footprint(PolygonView local, double x, double z, double yaw);

// ray entry parameter into an axis-aligned box [lo, hi] (kInf when missed; 0 when inside)
double ray_box_entry(const double lo[3], const double hi[3], const double o[3], const double d[3]);

// bounds of a polygon
struct Box2 {
  double min_x = kInf, min_z = kInf, max_x = -kInf, max_z = -kInf;
};
Box2 polygon_bounds(PolygonView p);
// true when the boxes are apart: a positive gap along x or z. Two convex polygons inside apart
// boxes are apart too, so polygons_overlap is false for them at any tolerance >= 0 (a quick
// rejection before it)
inline bool boxes_apart(const Box2& a, const Box2& b) {
  return a.max_x < b.min_x || b.max_x < a.min_x || a.max_z < b.min_z || b.max_z < a.min_z;
}

// A convex prism: footprint (world, CCW) extruded from y = 0 to y = height, as half-spaces
// n.x * x + n.z * z <= c for every edge, ready for ray clipping.
struct Prism {
  static constexpr int kMaxSides = 64;
  int sides = 0;
  double nx[kMaxSides], nz[kMaxSides], c[kMaxSides];
  double height = 0;
  double base = 0;  // y of the bottom face (0: on the floor; its support's top when stacked)
};
Prism make_prism(PolygonView footprint_world, double height, double base = 0.0);

// ray origin o, direction d (both world): parameter t of the first entry into the prism, or kInf
double ray_prism_entry(const Prism& prism, const double o[3], const double d[3]);

// the part of a ray inside a prism: entry t_in (0 when the origin is inside) and exit t_out;
// t_in = t_out = kInf when the ray misses it
struct RaySpan {
  double t_in = kInf, t_out = kInf;
  bool hit() const { return t_in < kInf; }
};
RaySpan ray_prism_span(const Prism& prism, const double o[3], const double d[3]);

// the convex hull of a point set, counter-clockwise, without collinear points (Andrew's
// monotone chain); fewer than 3 points are returned sorted by (x, z)
std::vector<Vec2> convex_hull(std::vector<Vec2> points);

}  // namespace laxray
