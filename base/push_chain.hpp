#pragma once
// The push physics on world footprints: one convex polygon translates along a direction in the
// floor plane with exact continuous collision; the polygons it meets are carried along for the
// rest of the push (chains of any length); the push stops when the chain meets a wall of the
// interior. The target polygon is carried like any other or stops the push. The engine's push
// (engine/push.hpp) runs on this, and so do planners that simulate a shelf they only
// hypothesise (policies/belief.hpp): one physics for both.
//
// Stacks (optional: base heights, heights and supports given): a polygon is a prism over
// [base, base + height]; the moving group is the pushed polygon and everything resting on it,
// a polygon met joins with everything resting on it, two polygons collide only where their
// height ranges overlap with positive length, and a moving polygon whose support is not moving
// slides on it: the push stops when its footprint reaches the edge of the support's (nothing
// topples). Without them (null pointers) every polygon is on the floor and the arithmetic is
// the flat world's.
#include <cstdint>
#include <vector>

#include "laxray/base/geometry.hpp"

namespace laxray {

struct ChainPolygons {
  std::vector<Vec2>* world = nullptr;  // (total vertices) polygon i is [offset[i], +count[i])
  const uint32_t* offset = nullptr;    // (n)
  const uint32_t* count = nullptr;     // (n)
  int n = 0;
  // stacks: all three or none (null: every polygon on the floor, nothing resting on another)
  const double* base = nullptr;      // (n) y of each bottom face
  const double* height = nullptr;    // (n)
  const int32_t* support = nullptr;  // (n) the polygon each rests on, -1: the floor
  PolygonView polygon(int i) const { return {world->data() + offset[i], count[i]}; }
  bool stacked() const { return support != nullptr; }
  // whether i and j can collide: always in the flat world; with stacks, where their height
  // ranges overlap by more than a nanometre (one resting on the other only touches it)
  bool levels_overlap(int i, int j) const {
    if (!stacked()) return true;
    constexpr double kTolerance = 1e-9;
    return base[i] < base[j] + height[j] - kTolerance && base[j] < base[i] + height[i] - kTolerance;
  }
};

// the polygons resting on polygon i, directly or higher up, in breadth-first order (i excluded;
// none in the flat world)
std::vector<int> polygons_above(const ChainPolygons& polygons, int i);

struct ChainPush {
  double moved = 0;          // distance travelled by the pushed polygon
  std::vector<int> carried;  // polygons that moved, the pushed one first, in contact order
  // kSupportEdge: a sliding polygon's footprint reached the edge of its support's
  enum class Stop { kCompleted, kWall, kTarget, kSupportEdge } stop = Stop::kCompleted;
};

// Push polygon `object` by `distance` >= 0 along the unit vector `dir`, inside `inside`. The
// polygons (and, per polygon, x[i] and z[i]: their positions, advanced with them) are updated in
// place. `target` (or -1) stops the push when `target_stops`, and is carried otherwise. No
// argument checks: the callers validate.
ChainPush push_chain(const ChainPolygons& polygons, const Box2& inside, int target,
                     bool target_stops, int object, Vec2 dir, double distance, double* x,
                     double* z);

// A blade's lateral push beside a polygon: the blade enters from the shelf opening (z = 0) in a
// slot one blade thick beside the polygon's bounds up to its mid-depth, clear of every other
// polygon and inside the walls, and pushes it towards the other side up to contact with the
// nearest polygon or wall (less one blade thickness with `blade_margin`), or half of that.
// With stacks the blade spans the pushed polygon's height range: the slot need only be clear of
// the polygons whose height ranges overlap it, and the free run is the moving group's (the
// polygon and everything on it) up to a contact, a wall or the polygon's support's edge.
struct EdgePush {
  int object = -1;
  int side = 0;  // -1: blade at the left edge (pushes +x); +1: at the right edge
  double slot_x0 = 0, slot_x1 = 0, q_z = 0;  // the blade's slot and depth
  double distance = 0;                       // signed along x
  bool half = false;                         // half the way to contact
};
// every such push of every polygon but `target` (sides -1 then +1, full then half), skipping
// those shorter than `min_distance`
std::vector<EdgePush> edge_pushes(const ChainPolygons& polygons, const Box2& inside, int target,
                                  double blade, bool blade_margin, bool half_steps,
                                  double min_distance);

// The push-distance grid: b x 2^k (k = 0, 1, ...), b = min_distance (1 cm when min_distance is
// 0). A planner that proposes distances
// of its own (belief's sampled pushes) snaps them down onto it, so that the finite set of grid
// pushes of every seen object bounds them (the optimum's action set, privileged/optimal.hpp):
// snapping down loses at most half a push, and a push never runs further than proposed.
// snap_push_distance: the sign of `distance` times the largest grid value <= |distance| (0 when
// |distance| < b); push_distance_grid: the grid values <= max_distance, ascending.
double snap_push_distance(double distance, double min_distance);
std::vector<double> push_distance_grid(double min_distance, double max_distance);

}  // namespace laxray
