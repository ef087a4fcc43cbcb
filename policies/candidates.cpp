#include "laxray/policies/candidates.hpp"

#include <algorithm>
#include <cmath>

#include "laxray/base/camera.hpp"

namespace laxray {

namespace {

// do the z ranges [a0, a1] and [b0, b1] overlap (strictly)?
inline bool overlaps(double a0, double a1, double b0, double b1) {
  return a0 < b1 && b0 < a1;
}

// the obstacles a push must not run into: every other object's box and the seen target's box
std::vector<const ObjectEstimate*> obstacles(const SceneEstimate& est, const ObjectEstimate& self) {
  std::vector<const ObjectEstimate*> out;
  for (const ObjectEstimate& o : est.objects)
    if (&o != &self) out.push_back(&o);
  if (est.target_seen) out.push_back(&est.target);
  return out;
}

}  // namespace

std::vector<PushAction> candidate_pushes(const Observation& obs, const SceneEstimate& est,
                                         const CandidateOptions& options) {
  const PinholeCamera cam(obs.camera);
  const double wall = obs.shelf.width / 2, blade = obs.blade_thickness;
  std::vector<PushAction> out;
  for (const ObjectEstimate& o : est.objects) {
    const auto others = obstacles(est, o);
    for (int side : {-1, +1}) {
      const double dir = -side;  // blade on the left pushes right
      // the blade's slot beside the object, from the opening to the object's mid-depth
      const double slot_x0 = side < 0 ? o.x_min - blade : o.x_max;
      const double slot_x1 = side < 0 ? o.x_min : o.x_max + blade;
      const double q_z = o.mid_depth();
      if (slot_x0 < -wall || slot_x1 > wall) continue;
      bool blocked = false;
      for (const ObjectEstimate* b : others)
        if (overlaps(slot_x0, slot_x1, b->x_min, b->x_max) &&
            overlaps(0.0, q_z, b->z_front, b->z_back))
          blocked = true;
      if (blocked) continue;
      // free run along the push direction until another known box or the wall
      double room = dir > 0 ? wall - o.x_max : o.x_min + wall;
      for (const ObjectEstimate* b : others) {
        if (!overlaps(o.z_front, o.z_back, b->z_front, b->z_back)) continue;
        if (dir > 0 && b->x_min >= o.x_max - 1e-9) room = std::min(room, b->x_min - o.x_max);
        if (dir < 0 && b->x_max <= o.x_min + 1e-9) room = std::min(room, o.x_min - b->x_max);
        // boxes that already overlap in x (estimation error) block the push entirely
        if (b->x_min < o.x_max - 1e-9 && b->x_max > o.x_min + 1e-9) room = 0;
      }
      // stop a blade's width short of the obstacle so the object can still be reached later
      if (options.blade_margin) room -= blade;
      if (room < options.min_push_distance) continue;
      PushAction a;
      a.label = o.label;
      a.side = side;
      a.q_shelf[0] = 0.5 * (slot_x0 + slot_x1);
      a.q_shelf[1] = options.blade_height;
      a.q_shelf[2] = q_z;
      cam.to_camera(a.q_shelf, a.q_camera);
      a.distance = dir * room;
      // image shift of the object's centre at mid-height when it moves by the distance
      const double y_mid = 0.5 * std::max(0.0, o.y_max);
      const double before[3] = {0.5 * (o.x_min + o.x_max), y_mid, q_z};
      const double after[3] = {before[0] + a.distance, y_mid, q_z};
      double u0, v0, u1, v1;
      if (cam.project(before, u0, v0) && cam.project(after, u1, v1))
        a.pixel_shift = static_cast<int>(std::lround(u1 - u0));
      out.push_back(a);
    }
  }
  return out;
}

PushAction blade_push_action(const Camera& camera, uint8_t label, int side, double slot_x0,
                             double slot_x1, double q_z, double distance, double y_top,
                             const CandidateOptions& options) {
  const PinholeCamera cam(camera);
  PushAction a;
  a.label = label;
  a.side = side;
  a.q_shelf[0] = 0.5 * (slot_x0 + slot_x1);
  a.q_shelf[1] = options.blade_height;
  a.q_shelf[2] = q_z;
  cam.to_camera(a.q_shelf, a.q_camera);
  a.distance = distance;
  const double before[3] = {a.q_shelf[0] - side * 0.5 * (slot_x1 - slot_x0), 0.5 * y_top, q_z};
  const double after[3] = {before[0] + distance, before[1], q_z};
  double u0, v0, u1, v1;
  if (cam.project(before, u0, v0) && cam.project(after, u1, v1))
    a.pixel_shift = static_cast<int>(std::lround(u1 - u0));
  return a;
}

}  // namespace laxray
