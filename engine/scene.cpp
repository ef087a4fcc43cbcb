#include "laxray/engine/scene.hpp"

#include <cmath>
#include <sstream>

#include "laxray/base/error.hpp"

namespace laxray {

const double kTargetAspectRatios[5] = {0.5, 1.0, 2.0, 3.0, 4.0};

const char* object_kind_name(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::kTarget:
      return "target";
    case ObjectKind::kCuboid:
      return "cuboid";
    case ObjectKind::kCylinder:
      return "cylinder";
    case ObjectKind::kPolygon:
      return "polygon";
  }
  return "?";
}

const char* target_contact_name(SceneModel::TargetContact contact) {
  return contact == SceneModel::TargetContact::kStops ? "stops" : "carried";
}

SceneModel::TargetContact parse_target_contact(const std::string& name, const std::string& path) {
  if (name == "carried") return SceneModel::TargetContact::kCarried;
  if (name == "stops") return SceneModel::TargetContact::kStops;
  throw Error(path + " must be \"carried\" (the paper's FOSS) or \"stops\" (got \"" + name + "\")");
}

std::array<double, 9> camera_rotation(const Camera& c) {
  // columns are the camera axes in the shelf frame: x right, y down, z forward. Start from the
  // straight-ahead view (cam x = +x, cam y = -y, cam z = +z), pitch about cam x, then yaw.
  const double p = c.pitch_deg * M_PI / 180, w = c.yaw_deg * M_PI / 180;
  const double cp = std::cos(p), sp = std::sin(p), cw = std::cos(w), sw = std::sin(w);
  // pitched axes before yaw
  const double xa[3] = {1, 0, 0};
  const double ya[3] = {0, -cp, -sp};  // image-down tilts back towards the camera
  const double za[3] = {0, -sp, cp};   // forward tilts down
  auto yawed = [&](const double a[3], double out[3]) {
    out[0] = cw * a[0] + sw * a[2];
    out[1] = a[1];
    out[2] = -sw * a[0] + cw * a[2];
  };
  double X[3], Y[3], Z[3];
  yawed(xa, X);
  yawed(ya, Y);
  yawed(za, Z);
  return {X[0], Y[0], Z[0], X[1], Y[1], Z[1], X[2], Y[2], Z[2]};
}

size_t SceneModel::add_object(ObjectKind k, const std::vector<Vec2>& fp, double h,
                              std::array<uint8_t, 3> rgb) {
  const size_t i = kind.size();
  if (k == ObjectKind::kTarget) target = static_cast<int>(i);
  kind.push_back(k);
  footprint_offset.push_back(static_cast<uint32_t>(footprint.size()));
  footprint_count.push_back(static_cast<uint32_t>(fp.size()));
  footprint.insert(footprint.end(), fp.begin(), fp.end());
  height.push_back(h);
  color.push_back(rgb);
  return i;
}

void world_footprints(const SceneModel& m, const SceneState& s, std::vector<Vec2>& out) {
  out.resize(m.footprint.size());
  for (size_t i = 0; i < m.object_count(); ++i) {
    const double c = std::cos(s.yaw[i]), sn = std::sin(s.yaw[i]);
    const uint32_t o = m.footprint_offset[i];
    for (uint32_t k = 0; k < m.footprint_count[i]; ++k)
      out[o + k] = place_point(m.footprint[o + k], s.x[i], s.z[i], c, sn);
  }
}

std::vector<Vec2> world_footprint(const SceneModel& m, const SceneState& s, size_t i) {
  return place_footprint(m.local_footprint(i), s.x[i], s.z[i], s.yaw[i]);
}

bool is_stacked(const SceneState& s) {
  for (int32_t k : s.support)
    if (k >= 0) return true;
  return false;
}

double base_height(const SceneModel& m, const SceneState& s, size_t i) {
  double y = 0;
  for (int k = support_of(s, i); k >= 0; k = support_of(s, static_cast<size_t>(k)))
    y += m.height[static_cast<size_t>(k)];
  return y;
}

void base_heights(const SceneModel& m, const SceneState& s, std::vector<double>& out) {
  out.resize(m.object_count());
  for (size_t i = 0; i < out.size(); ++i) out[i] = base_height(m, s, i);
}

int stack_level(const SceneState& s, size_t i) {
  int level = 0;
  for (int k = support_of(s, i); k >= 0; k = support_of(s, static_cast<size_t>(k))) ++level;
  return level;
}

std::vector<int> objects_above(const SceneState& s, size_t i) {
  std::vector<int> out;
  if (s.support.empty()) return out;
  std::vector<int> frontier{static_cast<int>(i)};
  while (!frontier.empty()) {
    std::vector<int> next;
    for (int f : frontier)
      for (size_t j = 0; j < s.support.size(); ++j)
        if (s.support[j] == f) next.push_back(static_cast<int>(j));
    out.insert(out.end(), next.begin(), next.end());
    frontier.swap(next);
  }
  return out;
}

Box2 shelf_interior(const Shelf& shelf) {
  return {-shelf.width / 2, 0.0, shelf.width / 2, shelf.depth};
}

TargetShape target_for_aspect_ratio(double r) {
  if (!(r > 0) || !std::isfinite(r)) throw Error("target aspect ratio must be positive and finite");
  const double w = 0.07 / std::sqrt(r);
  return {w, w, 0.07 * std::sqrt(r)};
}

namespace {

void require_positive(double v, const std::string& field) {
  if (!std::isfinite(v) || !(v > 0)) {
    std::ostringstream msg;
    msg << field << " must be a positive finite number (got " << v << ")";
    throw Error(msg.str());
  }
}

void require_finite(double v, const std::string& field) {
  if (!std::isfinite(v)) throw Error(field + " must be a finite number");
}

// the support graph: indices in range, no object on itself or in a cycle, the target on the
// floor with nothing on it
void validate_supports(const SceneModel& m, const SceneState& s) {
  const size_t n = m.object_count();
  if (s.support.empty()) return;
  if (s.support.size() != n) throw Error("scene state must hold one support per object, or none");
  for (size_t i = 0; i < n; ++i) {
    const std::string name = "objects[" + std::to_string(i) + "].support";
    const int k = s.support[i];
    if (k < -1 || k >= static_cast<int>(n) || k == static_cast<int>(i))
      throw Error(name + " must be another object's index or absent for the floor (got " +
                  std::to_string(k) + ")");
    if (k >= 0 && m.kind[i] == ObjectKind::kTarget)
      throw Error(name + ": the target rests on the floor");
    if (k >= 0 && m.kind[static_cast<size_t>(k)] == ObjectKind::kTarget)
      throw Error(name + ": nothing rests on the target");
    // a chain longer than n has a cycle
    size_t steps = 0;
    for (int a = k; a >= 0; a = s.support[static_cast<size_t>(a)])
      if (++steps > n) throw Error(name + " is part of a cycle of supports");
  }
}

}  // namespace

void validate_scene(const Scene& scene) {
  const SceneModel& m = scene.model;
  const SceneState& s = scene.state;
  require_positive(m.shelf.width, "shelf.width");
  require_positive(m.shelf.depth, "shelf.depth");
  require_positive(m.shelf.height, "shelf.height");
  require_positive(m.shelf.wall_thickness, "shelf.wall_thickness");
  require_positive(m.blade_thickness, "blade_thickness");
  const Camera& c = m.camera;
  if (c.width < 1 || c.height < 1 || c.width > 8192 || c.height > 8192)
    throw Error("camera.width and camera.height must be in [1, 8192] pixels");
  require_positive(c.fx, "camera.fx");
  require_positive(c.fy, "camera.fy");
  require_finite(c.cx, "camera.cx");
  require_finite(c.cy, "camera.cy");
  for (int k = 0; k < 3; ++k) require_finite(c.position[k], "camera.position");
  require_finite(c.yaw_deg, "camera.yaw_deg");
  require_finite(c.pitch_deg, "camera.pitch_deg");

  const size_t n = m.object_count();
  if (s.x.size() != n || s.z.size() != n || s.yaw.size() != n)
    throw Error("scene state must hold one pose per object");
  int targets = 0;
  for (size_t i = 0; i < n; ++i) {
    const std::string name = "objects[" + std::to_string(i) + "]";
    if (m.kind[i] == ObjectKind::kTarget) ++targets;
    require_positive(m.height[i], name + ".height");
    if (m.height[i] > m.shelf.height) throw Error(name + ".height exceeds the shelf height");
    require_finite(s.x[i], name + ".pose");
    require_finite(s.z[i], name + ".pose");
    require_finite(s.yaw[i], name + ".pose");
    const PolygonView fp = m.local_footprint(i);
    for (size_t k = 0; k < fp.n; ++k) {
      require_finite(fp.v[k].x, name + ".footprint");
      require_finite(fp.v[k].z, name + ".footprint");
    }
    if (fp.n > static_cast<size_t>(Prism::kMaxSides))
      throw Error(name + ".footprint has more than 64 vertices");
    if (!polygon_is_convex_ccw(fp))
      throw Error(name + ".footprint must be a convex counter-clockwise polygon of >= 3 vertices");
  }
  if (targets != 1)
    throw Error("a scene needs exactly one object of kind \"target\" (found " +
                std::to_string(targets) + ")");
  validate_supports(m, s);

  // inside the shelf, and no two objects overlapping
  std::vector<Vec2> world;
  world_footprints(m, s, world);
  const Box2 inside = shelf_interior(m.shelf);
  const double tol = 1e-9;
  for (size_t i = 0; i < n; ++i) {
    const Box2 b = polygon_bounds({world.data() + m.footprint_offset[i], m.footprint_count[i]});
    if (b.min_x < inside.min_x - tol || b.max_x > inside.max_x + tol ||
        b.min_z < inside.min_z - tol || b.max_z > inside.max_z + tol)
      throw Error("objects[" + std::to_string(i) + "] lies outside the shelf interior");
  }
  // stacked: resting within the support's top face (the stacking rule), and under the top board
  auto footprint_of = [&](size_t i) -> PolygonView {
    return {world.data() + m.footprint_offset[i], m.footprint_count[i]};
  };
  std::vector<double> base;
  base_heights(m, s, base);
  for (size_t i = 0; i < n; ++i) {
    const int k = support_of(s, i);
    if (k >= 0 && !polygon_within(footprint_of(i), footprint_of(static_cast<size_t>(k)), 1e-9))
      throw Error("objects[" + std::to_string(i) +
                  "] is unsupported: its footprint is not within "
                  "the top face of objects[" +
                  std::to_string(k) + "], its support");
    if (base[i] + m.height[i] > m.shelf.height + tol)
      throw Error("objects[" + std::to_string(i) + "] reaches above the shelf height (top at " +
                  std::to_string(base[i] + m.height[i]) + " m)");
  }
  // no two objects overlapping where their height ranges overlap (an object touches its support)
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      if (base[i] < base[j] + m.height[j] - tol && base[j] < base[i] + m.height[i] - tol &&
          polygons_overlap(footprint_of(i), footprint_of(j)))
        throw Error("objects[" + std::to_string(i) + "] and objects[" + std::to_string(j) +
                    "] overlap");
}

}  // namespace laxray
