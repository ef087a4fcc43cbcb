#include "laxray/policies/candidates.hpp"

#include <algorithm>
#include <cmath>

#include "laxray/base/camera.hpp"

namespace laxray {

const OptionTable<CandidateOptions>& candidate_option_table() {
  using C = CandidateOptions;
  static const OptionTable<C> table = [] {
    OptionTable<C> t;
    t.real("blade_height", &C::blade_height, above(0),
           "m above the floor: low, so objects slide, not topple")
        .real("min_push_distance", &C::min_push_distance, at_least(0),
              "m; shorter pushes are within estimation error")
        .flag("blade_margin", &C::blade_margin,
              "stop a push one blade short of the next known object or wall (false: up to "
              "contact, the paper's)")
        .flag("futile_memory", &C::futile_memory,
              "drop pushes that moved nothing before (false: the paper's)")
        .flag("baseline_cover_rule", &C::baseline_cover_rule,
              "M-DAR and Gupta-2013 keep DAR's cover rule too (false: DAR only, as §IV-B states "
              "it)")
        .choice("distance", &C::distance,
                {{"boxes", C::Distance::kBoxes}, {"masks", C::Distance::kMasks}},
                "a push runs to the next estimated 3-D box (ours) or to the next seen mask in "
                "the image, at the pushed object's depth")
        .choice("slot_depth", &C::slot_depth,
                {{"front", C::SlotDepth::kFront},
                 {"mid", C::SlotDepth::kMid},
                 {"back", C::SlotDepth::kBack}},
                "the blade's slot must be free from the opening to the object's seen front, "
                "its estimated mid-depth (ours) or its estimated back")
        .real("slot_width", &C::slot_width, closed(1, 4),
              "the blade's slot width, in blade thicknesses")
        .choice("area_ties", &C::area_ties, {{"first", C::Ties::kFirst}, {"last", C::Ties::kLast}},
                "DAR's, M-DAR's and Gupta-2013's ties of area reduction: the first push in "
                "candidate order (ours) or the last")
        .choice("scan_ties", &C::scan_ties, {{"first", C::Ties::kFirst}, {"last", C::Ties::kLast}},
                "Scan's ties (equal distances; equal object pixels in both image halves): the "
                "first in candidate order, +x first (ours), or the last")
        .choice("mdar_undo", &C::mdar_undo,
                {{"allow", C::MdarUndo::kAllow}, {"next_best", C::MdarUndo::kNextBest}},
                "M-DAR's best push undoing its last (the same object back): take it (ours) or "
                "the best other push");
    return t;
  }();
  return table;
}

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

// The room of `o` pushed along `dir` read in image space (CandidateOptions::kMasks): in every
// row of its mask, the first pixel beyond its mask in the push direction that shows another
// object or the seen target, back-projected onto the plane of o's seen front; the nearest such
// point over the rows bounds the room (the wall's room when no row meets one).
double mask_room(const Observation& obs, const PinholeCamera& cam, const ObjectEstimate& o,
                 double dir, double wall_room) {
  const int W = obs.width(), H = obs.height();
  // the image's x direction: whether u grows with the shelf's x at o's front
  double a[3], b[3];
  cam.back_project(o.u_min, 0.5 * H, 1.0, a);
  cam.back_project(o.u_max + 1, 0.5 * H, 1.0, b);
  const int step = ((b[0] - a[0]) * dir > 0) ? 1 : -1;
  double room = wall_room;
  for (int v = 0; v < H; ++v) {
    const uint8_t* row = obs.labels.data() + static_cast<size_t>(v) * W;
    const uint8_t* seen = obs.target_mask.data() + static_cast<size_t>(v) * W;
    // o's last pixel in this row along the push direction
    int edge = -1;
    for (int u = step > 0 ? o.u_min : o.u_max; u >= o.u_min && u <= o.u_max; u += step)
      if (row[u] == o.label) edge = u;
    if (edge < 0) continue;
    for (int u = edge + step; u >= 0 && u < W; u += step) {
      if (row[u] == o.label) continue;
      if (row[u] == kNoObject && !seen[u]) continue;
      // the ray through the near side of that pixel, on the plane z = o's seen front
      double d[3];
      cam.ray_direction(step > 0 ? u - 0.5 : u + 0.5, v, d);
      if (std::abs(d[2]) < 1e-12) break;
      const double t = (o.z_front - cam.origin[2]) / d[2];
      const double x = cam.origin[0] + t * d[0];
      room = std::min(room, dir > 0 ? x - o.x_max : o.x_min - x);
      break;
    }
  }
  return std::max(0.0, room);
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
      // the blade's slot beside the object (slot_width blades wide), from the opening to the
      // object's seen front, mid-depth or estimated back; the blade pushes at its mid-depth
      const double width = options.slot_width * blade;
      const double slot_x0 = side < 0 ? o.x_min - width : o.x_max;
      const double slot_x1 = side < 0 ? o.x_min : o.x_max + width;
      const double q_z = o.mid_depth();
      const double slot_z = options.slot_depth == CandidateOptions::SlotDepth::kFront  ? o.z_front
                            : options.slot_depth == CandidateOptions::SlotDepth::kBack ? o.z_back
                                                                                       : q_z;
      if (slot_x0 < -wall || slot_x1 > wall) continue;
      bool blocked = false;
      for (const ObjectEstimate* b : others)
        if (overlaps(slot_x0, slot_x1, b->x_min, b->x_max) &&
            overlaps(0.0, slot_z, b->z_front, b->z_back))
          blocked = true;
      if (blocked) continue;
      // free run along the push direction until another known box or the wall
      const double wall_room = dir > 0 ? wall - o.x_max : o.x_min + wall;
      double room = wall_room;
      if (options.distance == CandidateOptions::Distance::kMasks) {
        room = mask_room(obs, cam, o, dir, wall_room);
      } else {
        for (const ObjectEstimate* b : others) {
          if (!overlaps(o.z_front, o.z_back, b->z_front, b->z_back)) continue;
          if (dir > 0 && b->x_min >= o.x_max - 1e-9) room = std::min(room, b->x_min - o.x_max);
          if (dir < 0 && b->x_max <= o.x_min + 1e-9) room = std::min(room, o.x_min - b->x_max);
          // boxes that already overlap in x (estimation error) block the push entirely
          if (b->x_min < o.x_max - 1e-9 && b->x_max > o.x_min + 1e-9) room = 0;
        }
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

bool half_push(const PushAction& push, const CandidateOptions& options, PushAction& half) {
  half = push;
  half.distance *= 0.5;
  half.pixel_shift /= 2;
  return std::abs(half.distance) >= options.min_push_distance;
}

PushAction blade_push_action(const Camera& camera, uint8_t label, int side, double slot_x0,
                             double slot_x1, double q_z, double distance, double y_top,
                             const CandidateOptions& options, double base) {
  const PinholeCamera cam(camera);
  PushAction a;
  a.label = label;
  a.side = side;
  a.q_shelf[0] = 0.5 * (slot_x0 + slot_x1);
  // on the floor (base 0) these sums are exact: the flat world's values bit for bit
  a.q_shelf[1] = base + options.blade_height;
  a.q_shelf[2] = q_z;
  cam.to_camera(a.q_shelf, a.q_camera);
  a.distance = distance;
  const double before[3] = {a.q_shelf[0] - side * 0.5 * (slot_x1 - slot_x0), base + 0.5 * y_top,
                            q_z};
  const double after[3] = {before[0] + distance, before[1], q_z};
  double u0, v0, u1, v1;
  if (cam.project(before, u0, v0) && cam.project(after, u1, v1))
    a.pixel_shift = static_cast<int>(std::lround(u1 - u0));
  return a;
}

}  // namespace laxray
