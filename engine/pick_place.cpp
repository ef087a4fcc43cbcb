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

// a state's true geometry as the checks read it: every object's world footprint (flat, the
// model's offsets), base and bounds (the quick rejection before an overlap test)
struct TrueGeometry {
  std::vector<Vec2> world;
  std::vector<double> base;
  std::vector<Box2> bounds;

  TrueGeometry(const SceneModel& m, const SceneState& s) {
    world_footprints(m, s, world);
    base_heights(m, s, base);
    for (size_t j = 0; j < m.object_count(); ++j) bounds.push_back(polygon_bounds(footprint(m, j)));
  }
  PolygonView footprint(const SceneModel& m, size_t j) const {
    return {world.data() + m.footprint_offset[j], m.footprint_count[j]};
  }
};

// polygons_overlap of a footprint and object j's, rejected first by their bounds (apart bounds:
// no overlap, whatever polygons_overlap's tolerance)
bool overlaps(const SceneModel& m, const TrueGeometry& g, PolygonView fp, const Box2& b, size_t j) {
  return !boxes_apart(b, g.bounds[j]) && polygons_overlap(fp, g.footprint(m, j));
}

// why a landing of `object` at footprint `place` on `support` breaks a rule ("" when it holds):
// inside the walls (the blade thickness from the side walls, as the generator places), the
// stacking rule, no overlap with any object, a support that may carry it
std::string landing_fault(const SceneModel& m, const SceneState& s, int object,
                          const std::vector<Vec2>& place, int support, const TrueGeometry& g) {
  const PolygonView fp{place.data(), place.size()};
  const Box2 b = polygon_bounds(fp);
  const Box2 in = shelf_interior(m.shelf);
  const double side = m.blade_thickness;
  if (b.min_x < in.min_x + side || b.max_x > in.max_x - side || b.min_z < in.min_z ||
      b.max_z > in.max_z)
    return "the place is not inside the walls (the blade thickness from the side walls)";
  const double h = m.height[static_cast<size_t>(object)];
  const double new_base = base_on(m, s, support);
  if (support >= 0) {
    const size_t k = static_cast<size_t>(support);
    if (support == object) return "the new support is the object itself";
    if (m.kind[k] == ObjectKind::kTarget) return "the new support is the target";
    const std::vector<int> above = objects_above(s, static_cast<size_t>(object));
    if (std::find(above.begin(), above.end(), support) != above.end())
      return "the new support rests on the object";
    if (!polygon_within(fp, g.footprint(m, k), kTolerance))
      return "the footprint is not within the top face of " + object_name(support);
  }
  if (new_base + h > m.shelf.height + kTolerance) return "the top would be above the shelf height";
  for (size_t j = 0; j < m.object_count(); ++j) {
    if (static_cast<int>(j) == object) continue;
    if (heights_overlap(new_base, new_base + h, g.base[j], g.base[j] + m.height[j]) &&
        overlaps(m, g, fp, b, j))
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

// check 3 of pick_and_place: the landing; `moved` gets the state with the object translated
PickPlaceResult landing(const SceneModel& m, const SceneState& s, int object, Vec2 translation,
                        int new_support, const TrueGeometry& g, SceneState& moved) {
  // the footprint where the move puts it (the same doubles as the moved state's)
  moved = s;
  moved.x[static_cast<size_t>(object)] += translation.x;
  moved.z[static_cast<size_t>(object)] += translation.z;
  const std::vector<Vec2> place = world_footprint(m, moved, static_cast<size_t>(object));
  const std::string fault = landing_fault(m, s, object, place, new_support, g);
  if (!fault.empty()) return {PickPlaceResult::Outcome::kBlocked, fault};
  return {};
}

// check 4 of pick_and_place: the swept volume against every other object's true geometry
// (behind the pixel-sampled seen-free test)
PickPlaceResult sweep_meets(const SceneModel& m, int object, const std::vector<SweptPiece>& sweep,
                            const TrueGeometry& g) {
  for (const SweptPiece& piece : sweep) {
    const PolygonView fp{piece.footprint.data(), piece.footprint.size()};
    const Box2 b = polygon_bounds(fp);
    for (size_t j = 0; j < m.object_count(); ++j) {
      if (static_cast<int>(j) == object) continue;
      if (heights_overlap(piece.base, piece.base + piece.height, g.base[j],
                          g.base[j] + m.height[j]) &&
          overlaps(m, g, fp, b, j))
        return {PickPlaceResult::Outcome::kBlocked,
                "the swept volume meets " + object_name(static_cast<int>(j))};
    }
  }
  return {};
}

// checks 3 and 4 of pick_and_place on `sweep`
PickPlaceResult landing_and_sweep(const SceneModel& m, const SceneState& s, int object,
                                  Vec2 translation, int new_support,
                                  const std::vector<SweptPiece>& sweep, SceneState& moved) {
  const TrueGeometry g(m, s);
  const PickPlaceResult landed = landing(m, s, object, translation, new_support, g, moved);
  if (landed.outcome != PickPlaceResult::Outcome::kPlaced) return landed;
  return sweep_meets(m, object, sweep, g);
}

void check_request(const SceneModel& m, int object, int new_support) {
  const size_t n = m.object_count();
  if (object < 0 || object >= static_cast<int>(n)) throw Error("pick_and_place: no such object");
  if (object == m.target) throw Error("pick_and_place: the target is never picked");
  if (new_support < -1 || new_support >= static_cast<int>(n))
    throw Error("pick_and_place: the new support is no object");
}

// the move of a placed pick-and-place: `moved` (the object translated, its yaw kept) resting on
// the new support, into `s`
void settle(const SceneModel& m, SceneState& s, SceneState& moved, int object, int new_support) {
  if (new_support >= 0 || !moved.support.empty()) {
    moved.support.resize(m.object_count(), -1);
    moved.support[static_cast<size_t>(object)] = new_support;
  }
  s = std::move(moved);
}

// the picked object's own body, free space for its own move where the observation shows it
SweptPiece own_body(const SceneModel& m, const SceneState& s, int object) {
  const size_t i = static_cast<size_t>(object);
  return {world_footprint(m, s, i), base_height(m, s, i), m.height[i]};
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
  check_request(m, object, new_support);
  using Outcome = PickPlaceResult::Outcome;
  // 1. the suction cup lifts an object with nothing on it
  const std::vector<int> above = objects_above(s, static_cast<size_t>(object));
  if (!above.empty())
    return {Outcome::kCovered, object_name(above.front()) + " rests on " + object_name(object)};

  // 2. the swept volume in space the last observation saw free
  const std::vector<SweptPiece> sweep =
      true_pick_place_sweep(m, s, object, translation, new_support);
  if (!seen_free(seen, sweep, own_body(m, s, object), seg_id_of_object(object)))
    return {Outcome::kUnseen, "the swept volume is not in space the last observation saw free"};

  // 3. the landing, 4. the swept volume against the true geometry
  SceneState moved;
  const PickPlaceResult checked =
      landing_and_sweep(m, s, object, translation, new_support, sweep, moved);
  if (checked.outcome != Outcome::kPlaced) return checked;
  settle(m, s, moved, object, new_support);
  return {};
}

struct PickPlaceTrials::Geometry : TrueGeometry {
  using TrueGeometry::TrueGeometry;
};

PickPlaceTrials::PickPlaceTrials(const SceneModel& model, const SceneState& state,
                                 const SeenFreeField& seen)
    : model_(model), state_(state), seen_(seen), geometry_(new Geometry(model, state)) {}

PickPlaceTrials::~PickPlaceTrials() = default;

bool PickPlaceTrials::placed(int object, Vec2 translation, int new_support, SceneState& out) const {
  const SceneModel& m = model_;
  check_request(m, object, new_support);
  const size_t i = static_cast<size_t>(object);
  if (!objects_above(state_, i).empty()) return false;
  SceneState moved;
  if (landing(m, state_, object, translation, new_support, *geometry_, moved).outcome !=
      PickPlaceResult::Outcome::kPlaced)
    return false;
  const std::vector<SweptPiece> sweep =
      true_pick_place_sweep(m, state_, object, translation, new_support);
  if (sweep_meets(m, object, sweep, *geometry_).outcome != PickPlaceResult::Outcome::kPlaced)
    return false;
  if (!seen_.seen_free(sweep, own_body(m, state_, object), seg_id_of_object(object))) return false;
  settle(m, out, moved, object, new_support);
  return true;
}

}  // namespace laxray
