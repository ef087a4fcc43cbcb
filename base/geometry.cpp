#include "laxray/base/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace laxray {

double polygon_area(PolygonView p) {
  double twice = 0;
  for (size_t i = 0; i < p.n; ++i) twice += cross(p.v[i], p.v[(i + 1) % p.n]);
  return 0.5 * twice;
}

bool polygon_is_convex_ccw(PolygonView p) {
  if (p.n < 3) return false;
  // every turn is a left turn, and the edge direction turns once in all (2 pi): a star polygon
  // such as a pentagram also turns left everywhere but winds twice (4 pi)
  double turning = 0;
  for (size_t i = 0; i < p.n; ++i) {
    const Vec2 e0 = p.v[(i + 1) % p.n] - p.v[i];
    const Vec2 e1 = p.v[(i + 2) % p.n] - p.v[(i + 1) % p.n];
    if (!(cross(e0, e1) > 0)) return false;
    turning += std::atan2(cross(e0, e1), dot(e0, e1));
  }
  return turning < 3 * M_PI && polygon_area(p) > 0;
}

Box2 polygon_bounds(PolygonView p) {
  Box2 b;
  for (size_t i = 0; i < p.n; ++i) {
    b.min_x = std::min(b.min_x, p.v[i].x);
    b.max_x = std::max(b.max_x, p.v[i].x);
    b.min_z = std::min(b.min_z, p.v[i].z);
    b.max_z = std::max(b.max_z, p.v[i].z);
  }
  return b;
}

namespace {

// projection interval of a polygon on an axis
inline void project(PolygonView p, Vec2 axis, double& lo, double& hi) {
  lo = kInf;
  hi = -kInf;
  for (size_t i = 0; i < p.n; ++i) {
    const double s = dot(p.v[i], axis);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
}

// outward normal of edge i of a CCW polygon (x right, z away, seen from above): rotate the edge
// clockwise in the (x, z) plane, normalised so separations are true distances
inline Vec2 edge_normal(PolygonView p, size_t i) {
  const Vec2 e = p.v[(i + 1) % p.n] - p.v[i];
  const double len = std::sqrt(e.x * e.x + e.z * e.z);
  return {e.z / len, -e.x / len};
}

// visit every candidate separating axis of two convex polygons (edge normals of both)
template <class F>
inline void for_each_axis(PolygonView a, PolygonView b, F&& f) {
  for (size_t i = 0; i < a.n; ++i) f(edge_normal(a, i));
  for (size_t i = 0; i < b.n; ++i) f(edge_normal(b, i));
}

}  // namespace

double polygons_separation(PolygonView a, PolygonView b) {
  double best = -kInf;
  for_each_axis(a, b, [&](Vec2 axis) {
    double alo, ahi, blo, bhi;
    project(a, axis, alo, ahi);
    project(b, axis, blo, bhi);
    best = std::max(best, std::max(blo - ahi, alo - bhi));
  });
  return best;
}

bool polygons_overlap(PolygonView a, PolygonView b, double tolerance) {
  return polygons_separation(a, b) < -tolerance;
}

double sweep_time_of_impact(PolygonView a, PolygonView b, Vec2 dir, double t_max,
                            double tolerance) {
  // on every axis the moving interval [alo + t*s, ahi + t*s] must overlap [blo, bhi]; the
  // contact interval is the intersection over axes of the per-axis overlap intervals
  double t_enter = -kInf, t_exit = kInf;
  bool separated = false;
  for_each_axis(a, b, [&](Vec2 axis) {
    if (separated) return;
    double alo, ahi, blo, bhi;
    project(a, axis, alo, ahi);
    project(b, axis, blo, bhi);
    const double s = dot(dir, axis);
    // gap before contact on this axis (a below b, or a above b); touching counts as contact
    const double gap_ahead = blo - ahi;   // a must move +s to reach b
    const double gap_behind = alo - bhi;  // a must move -s to reach b
    // moving parallel to this axis: only a strict overlap can ever become a collision, so
    // sliding along a touching face is not one
    if (std::abs(s) < 1e-15) {
      if (gap_ahead > -tolerance || gap_behind > -tolerance) separated = true;
      return;
    }
    // times at which the intervals come within `tolerance` and stop overlapping (an exit at
    // t <= 0 means touching polygons moving apart)
    double t0, t1;
    if (s > 0) {
      t0 = (gap_ahead - tolerance) / s;
      t1 = (bhi - alo) / s;
    } else {
      t0 = (gap_behind - tolerance) / -s;
      t1 = (ahi - blo) / -s;
    }
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
  });
  if (separated || t_enter > t_exit) return kInf;
  // contact that lies entirely in the past (moving apart) or beyond the sweep
  if (t_exit <= 0 || t_enter > t_max) return kInf;
  // the mover stops within `tolerance` of true contact (never inside b); polygons that already
  // touch return 0
  return std::max(0.0, t_enter);
}

double containment_time_of_impact(PolygonView inner, PolygonView outer, Vec2 dir, double t_max) {
  double t = kInf;
  for (size_t k = 0; k < outer.n; ++k) {
    const Vec2 a = outer.v[k], e = outer.v[(k + 1) % outer.n] - a;
    const double len = std::sqrt(dot(e, e));
    // the inner vertices' distance to the left of edge a -> b (inside, for CCW) shrinks at
    // `rate` per unit of t; only edges the motion crosses limit it
    const double rate = -cross(e, dir) / len;
    if (!(rate > 1e-15)) continue;
    double slack = kInf;
    for (size_t i = 0; i < inner.n; ++i) slack = std::min(slack, cross(e, inner.v[i] - a) / len);
    t = std::min(t, std::max(0.0, slack / rate));
  }
  return t <= t_max ? t : kInf;
}

std::vector<Vec2> place_footprint(PolygonView local, double x, double z, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  std::vector<Vec2> out(local.n);
  for (size_t k = 0; k < local.n; ++k) out[k] = place_point(local.v[k], x, z, c, s);
  return out;
}

double ray_box_entry(const double lo[3], const double hi[3], const double o[3], const double d[3]) {
  double t_near = 0, t_far = kInf;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < lo[a] || o[a] > hi[a]) return kInf;
      continue;
    }
    double t0 = (lo[a] - o[a]) / d[a], t1 = (hi[a] - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    t_near = std::max(t_near, t0);
    t_far = std::min(t_far, t1);
    if (t_near > t_far) return kInf;
  }
  return t_near;
}

Prism make_prism(PolygonView f, double height, double base) {
  Prism prism;
  prism.sides = static_cast<int>(std::min<size_t>(f.n, Prism::kMaxSides));
  for (int i = 0; i < prism.sides; ++i) {
    const Vec2 n = edge_normal(f, static_cast<size_t>(i));
    prism.nx[i] = n.x;
    prism.nz[i] = n.z;
    prism.c[i] = dot(n, f.v[i]);
  }
  prism.height = height;
  prism.base = base;
  return prism;
}

namespace {

// Clips the ray against the two caps (slab in y) and each side plane, shrinking [t_near, t_far];
// false as soon as the ray misses (the interval only shrinks, so an early miss stays a miss)
bool clip_ray_prism(const Prism& p, const double o[3], const double d[3], double& t_near,
                    double& t_far) {
  t_near = 0;
  t_far = kInf;
  if (std::abs(d[1]) < 1e-15) {
    if (o[1] < p.base || o[1] > p.base + p.height) return false;
  } else {
    double ta = (p.base - o[1]) / d[1], tb = (p.base + p.height - o[1]) / d[1];
    if (ta > tb) std::swap(ta, tb);
    t_near = std::max(t_near, ta);
    t_far = std::min(t_far, tb);
  }
  for (int i = 0; i < p.sides; ++i) {
    const double denom = p.nx[i] * d[0] + p.nz[i] * d[2];
    const double dist = p.c[i] - (p.nx[i] * o[0] + p.nz[i] * o[2]);
    if (std::abs(denom) < 1e-15) {
      if (dist < 0) return false;
      continue;
    }
    const double t = dist / denom;
    if (denom < 0)
      t_near = std::max(t_near, t);  // entering through this face
    else
      t_far = std::min(t_far, t);
    if (t_near > t_far) return false;
  }
  return true;
}

}  // namespace

double ray_prism_entry(const Prism& p, const double o[3], const double d[3]) {
  double t_near, t_far;
  return clip_ray_prism(p, o, d, t_near, t_far) ? t_near : kInf;
}

RaySpan ray_prism_span(const Prism& p, const double o[3], const double d[3]) {
  // the same clipping as ray_prism_entry, keeping the far end too (a finite one only)
  double t_near, t_far;
  if (!clip_ray_prism(p, o, d, t_near, t_far) || t_near > t_far || !(t_far < kInf)) return {};
  return {t_near, t_far};
}

std::vector<Vec2> convex_hull(std::vector<Vec2> p) {
  std::sort(p.begin(), p.end(),
            [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.z < b.z); });
  if (p.size() < 3) return p;
  std::vector<Vec2> h(2 * p.size());
  size_t k = 0;
  auto turn = [](Vec2 o, Vec2 a, Vec2 b) { return cross(a - o, b - o); };
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && turn(h[k - 2], h[k - 1], p[i]) <= 1e-12) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && turn(h[k - 2], h[k - 1], p[i]) <= 1e-12) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

bool polygon_within(PolygonView inner, PolygonView outer, double tolerance) {
  for (size_t k = 0; k < outer.n; ++k) {
    const Vec2 a = outer.v[k], b = outer.v[(k + 1) % outer.n];
    const Vec2 e = b - a;
    const double len = std::sqrt(dot(e, e));
    // signed distance of each inner vertex to the left of edge a -> b (inside for CCW)
    for (size_t i = 0; i < inner.n; ++i)
      if (cross(e, inner.v[i] - a) < -tolerance * len) return false;
  }
  return true;
}

std::vector<Vec2> box_footprint(double sx, double sz) {
  return {{-sx / 2, -sz / 2}, {sx / 2, -sz / 2}, {sx / 2, sz / 2}, {-sx / 2, sz / 2}};
}

std::vector<Vec2> regular_polygon_footprint(double radius, int sides) {
  std::vector<Vec2> out;
  for (int k = 0; k < sides; ++k) {
    const double a = 2 * M_PI * (k + 0.5) / sides;
    out.push_back({radius * std::cos(a), radius * std::sin(a)});
  }
  return out;
}

}  // namespace laxray
