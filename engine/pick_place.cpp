#include "laxray/engine/pick_place.hpp"

#include <algorithm>

#include "laxray/base/error.hpp"
#include "laxray/engine/renderer.hpp"

namespace laxray {

const char* pick_place_outcome_name(PickPlaceResult::Outcome o) {
  switch (o) {
    case PickPlaceResult::Outcome::kPlaced:
      return "placed";
    case PickPlaceResult::Outcome::kCovered:
      return "covered";
    case PickPlaceResult::Outcome::kUnseen:
      return "unseen";
    case PickPlaceResult::Outcome::kBlocked:
      return "blocked";
    case PickPlaceResult::Outcome::kMissed:
      return "missed";
  }
  return "?";
}

namespace {

constexpr double kTolerance = 1e-9;  // validate_scene's

std::string object_name(int i) {
  return "objects[" + std::to_string(i) + "]";
}

// the bottom's y of an object resting on `support` (-1: the floor)
double base_on(const SceneModel& m, const SceneState& s, int support) {
  return support < 0 ? 0.0
                     : base_height(m, s, static_cast<size_t>(support)) +
                           m.height[static_cast<size_t>(support)];
}

// whether two height ranges [a0, a1] and [b0, b1] overlap with positive length
bool heights_overlap(double a0, double a1, double b0, double b1) {
  return a0 < b1 - kTolerance && b0 < a1 - kTolerance;
}

// why a landing of `object` at footprint `place` on `support` breaks a rule ("" when it holds):
// inside the walls (the blade thickness from the side walls, as the generator places), the
// stacking rule, no overlap with any object, a support that may carry it
std::string landing_fault(const SceneModel& m, const SceneState& s, int object,
                          const std::vector<Vec2>& place, int support,
                          const std::vector<Vec2>& world, const std::vector<double>& base) {
  const PolygonView fp{place.data(), place.size()};
  const Box2 b = polygon_bounds(fp);
  const Box2 in = shelf_interior(m.shelf);
  const double side = m.blade_thickness;
  if (b.min_x < in.min_x + side || b.max_x > in.max_x - side || b.min_z < in.min_z ||
      b.max_z > in.max_z)
    return "the place is not inside the walls (the blade thickness from the side walls)";
  auto footprint_of = [&](size_t i) -> PolygonView {
    return {world.data() + m.footprint_offset[i], m.footprint_count[i]};
  };
  const double h = m.height[static_cast<size_t>(object)];
  const double new_base = base_on(m, s, support);
  if (support >= 0) {
    const size_t k = static_cast<size_t>(support);
    if (support == object) return "the new support is the object itself";
    if (m.kind[k] == ObjectKind::kTarget) return "the new support is the target";
    const std::vector<int> above = objects_above(s, static_cast<size_t>(object));
    if (std::find(above.begin(), above.end(), support) != above.end())
      return "the new support rests on the object";
    if (!polygon_within(fp, footprint_of(k), kTolerance))
      return "the footprint is not within the top face of " + object_name(support);
  }
  if (new_base + h > m.shelf.height + kTolerance) return "the top would be above the shelf height";
  for (size_t j = 0; j < m.object_count(); ++j) {
    if (static_cast<int>(j) == object) continue;
    if (heights_overlap(new_base, new_base + h, base[j], base[j] + m.height[j]) &&
        polygons_overlap(fp, footprint_of(j)))
      return "the place overlaps " + object_name(static_cast<int>(j));
  }
  return "";
}

}  // namespace

std::vector<SweptPiece> true_pick_place_sweep(const SceneModel& m, const SceneState& s, int object,
                                              Vec2 translation, int new_support) {
  const size_t i = static_cast<size_t>(object);
  const std::vector<Vec2> fp = world_footprint(m, s, i);
  return pick_place_sweep({fp.data(), fp.size()}, base_height(m, s, i), m.height[i], translation,
                          base_on(m, s, new_support), m.shelf, m.blade_thickness);
}

namespace {

// checks 3 and 4 of pick_and_place on `sweep`: the landing, then the swept volume against every
// other object's true geometry; `moved` gets the state with the object translated
PickPlaceResult landing_and_sweep(const SceneModel& m, const SceneState& s, int object,
                                  Vec2 translation, int new_support,
                                  const std::vector<SweptPiece>& sweep, SceneState& moved) {
  using Outcome = PickPlaceResult::Outcome;
  const size_t n = m.object_count();
  std::vector<Vec2> world;
  world_footprints(m, s, world);
  std::vector<double> base;
  base_heights(m, s, base);
  // the footprint where the move puts it (the same doubles as the moved state's)
  moved = s;
  moved.x[static_cast<size_t>(object)] += translation.x;
  moved.z[static_cast<size_t>(object)] += translation.z;
  const std::vector<Vec2> place = world_footprint(m, moved, static_cast<size_t>(object));
  const std::string fault = landing_fault(m, s, object, place, new_support, world, base);
  if (!fault.empty()) return {Outcome::kBlocked, fault};

  // 4. the swept volume against every other object's true geometry (behind the pixel-sampled
  // seen-free test)
  for (const SweptPiece& piece : sweep)
    for (size_t j = 0; j < n; ++j) {
      if (static_cast<int>(j) == object) continue;
      if (heights_overlap(piece.base, piece.base + piece.height, base[j], base[j] + m.height[j]) &&
          polygons_overlap({piece.footprint.data(), piece.footprint.size()},
                           {world.data() + m.footprint_offset[j], m.footprint_count[j]}))
        return {Outcome::kBlocked, "the swept volume meets " + object_name(static_cast<int>(j))};
    }
  return {};
}

void check_request(const SceneModel& m, int object, int new_support) {
  const size_t n = m.object_count();
  if (object < 0 || object >= static_cast<int>(n)) throw Error("pick_and_place: no such object");
  if (object == m.target) throw Error("pick_and_place: the target is never picked");
  if (new_support < -1 || new_support >= static_cast<int>(n))
    throw Error("pick_and_place: the new support is no object");
}

}  // namespace

PickPlaceResult pick_place_geometry_check(const SceneModel& m, const SceneState& s, int object,
                                          Vec2 translation, int new_support) {
  check_request(m, object, new_support);
  const std::vector<int> above = objects_above(s, static_cast<size_t>(object));
  if (!above.empty())
    return {PickPlaceResult::Outcome::kCovered,
            object_name(above.front()) + " rests on " + object_name(object)};
  const std::vector<SweptPiece> sweep =
      true_pick_place_sweep(m, s, object, translation, new_support);
  SceneState moved;
  return landing_and_sweep(m, s, object, translation, new_support, sweep, moved);
}

PickPlaceResult pick_and_place(const SceneModel& m, SceneState& s, int object, Vec2 translation,
                               int new_support, const Observation& seen) {
  const size_t n = m.object_count();
  check_request(m, object, new_support);
  using Outcome = PickPlaceResult::Outcome;
  // 1. the suction cup lifts an object with nothing on it
  const std::vector<int> above = objects_above(s, static_cast<size_t>(object));
  if (!above.empty())
    return {Outcome::kCovered, object_name(above.front()) + " rests on " + object_name(object)};

  // 2. the swept volume in space the last observation saw free
  const std::vector<SweptPiece> sweep =
      true_pick_place_sweep(m, s, object, translation, new_support);
  // the object's own body is free space for its own move (where the observation shows it)
  const size_t i = static_cast<size_t>(object);
  const SweptPiece body{world_footprint(m, s, i), base_height(m, s, i), m.height[i]};
  if (!seen_free(seen, sweep, body, seg_id_of_object(object)))
    return {Outcome::kUnseen, "the swept volume is not in space the last observation saw free"};

  // 3. the landing, 4. the swept volume against the true geometry
  SceneState moved;
  const PickPlaceResult checked =
      landing_and_sweep(m, s, object, translation, new_support, sweep, moved);
  if (checked.outcome != Outcome::kPlaced) return checked;

  // the move: translated, yaw kept, resting on the new support
  if (new_support >= 0 || !moved.support.empty()) {
    moved.support.resize(n, -1);
    moved.support[static_cast<size_t>(object)] = new_support;
  }
  s = std::move(moved);
  return {};
}

}  // namespace laxray
