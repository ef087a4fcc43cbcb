#pragma once
// The scene: a constant model (shelf, camera, object shapes) shared by every rollout, and a
// small mutable state (object poses) that each rollout owns. Shapes are structure-of-arrays.
//
// Frames. The shelf frame has its origin on the floor at the centre of the front opening:
// x lateral (to the right as the camera sees it), y up, z into the shelf (away from the
// camera). The interior is x in [-width/2, width/2], y in [0, height], z in [0, depth].
// Footprints live in the (x, z) floor plane and are counter-clockwise when drawn with x to
// the right and z up the page. The camera frame is the RGB-D convention: x right, y down,
// z forward; depth is the camera-frame z of a surface point.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "laxray/base/geometry.hpp"
#include "laxray/base/shelf.hpp"

namespace laxray {

enum class ObjectKind : uint8_t { kTarget = 0, kCuboid = 1, kCylinder = 2, kPolygon = 3 };
const char* object_kind_name(ObjectKind kind);

// Constant description of a scene. Object i's footprint (object frame, CCW, centred near its
// origin) is footprint[footprint_offset[i] .. footprint_offset[i] + footprint_count[i]).
struct SceneModel {
  Shelf shelf;
  Camera camera;
  double blade_thickness = 0.01;  // m; also the generator's minimum wall clearance
  // What a push chain does when it meets the target. kCarried is the paper's FOSS (§V: "If an
  // object collides with another object during the push, both objects move together", no
  // exception for the target); kStops stops the push there, so the target never moves (§III's
  // assumption; this project's earlier rule, the option `generator.target_contact = stops`).
  enum class TargetContact : uint8_t { kCarried, kStops };
  TargetContact target_contact = TargetContact::kCarried;

  std::vector<ObjectKind> kind;               // (n_objects)
  std::vector<uint32_t> footprint_offset;     // (n_objects)
  std::vector<uint32_t> footprint_count;      // (n_objects)
  std::vector<Vec2> footprint;                // (total vertices) object frame
  std::vector<double> height;                 // (n_objects) m
  std::vector<std::array<uint8_t, 3>> color;  // (n_objects) sRGB
  int target = -1;                            // index of the one target object

  size_t object_count() const { return kind.size(); }
  PolygonView local_footprint(size_t i) const {
    return {footprint.data() + footprint_offset[i], footprint_count[i]};
  }
  // append an object, returning its index
  size_t add_object(ObjectKind kind, const std::vector<Vec2>& footprint_ccw, double height,
                    std::array<uint8_t, 3> color);
};

// Mutable per-rollout state: one planar pose per object, and what each object rests on.
//
// Stacks. An object rests on the floor or on exactly one other object, its support: its bottom
// face lies on the support's top face, and its whole world footprint lies within the support's
// (the stacking rule; nothing overhangs, so nothing topples). The target rests on the floor and
// nothing rests on it. `support` is empty in the paper's world (every object on the floor), so
// flat scenes, their files and their hashes are what they were before stacks existed.
struct SceneState {
  std::vector<double> x;         // (n_objects) m, shelf frame
  std::vector<double> z;         // (n_objects) m
  std::vector<double> yaw;       // (n_objects) rad, about +y; positive turns +x towards +z
  std::vector<int32_t> support;  // (n_objects) the object each rests on, -1: the floor; or empty
  bool operator==(const SceneState& o) const {
    return x == o.x && z == o.z && yaw == o.yaw && support == o.support;
  }
};

// the object i rests on (-1: the floor)
inline int support_of(const SceneState& s, size_t i) {
  return s.support.empty() ? -1 : s.support[i];
}
// whether any object rests on another
bool is_stacked(const SceneState& s);
// y of every object's bottom face: 0 on the floor, its support's top when stacked. Assumes the
// support graph is a forest (validate_scene checks it).
void base_heights(const SceneModel& model, const SceneState& state,
                  std::vector<double>& out);  // (n_objects) m
double base_height(const SceneModel& model, const SceneState& state, size_t i);
// 0 for an object on the floor, 1 for one resting on a floor object, ...
int stack_level(const SceneState& state, size_t i);
// the objects resting on object i, directly or higher up, in breadth-first order (i excluded)
std::vector<int> objects_above(const SceneState& state, size_t i);

// A scene as stored in a file: model plus the state it starts in.
struct Scene {
  SceneModel model;
  SceneState state;
};

// world footprints of every object for a state, flat like the model's (same offsets)
void world_footprints(const SceneModel& model, const SceneState& state,
                      std::vector<Vec2>& out);  // (total vertices)
// one object's world footprint
std::vector<Vec2> world_footprint(const SceneModel& model, const SceneState& state, size_t i);

// "carried" | "stops" (scene files and scenario keys); the parse throws naming `path`
const char* target_contact_name(SceneModel::TargetContact contact);
SceneModel::TargetContact parse_target_contact(const std::string& name, const std::string& path);

// the four interior wall limits as polygons can touch them
Box2 shelf_interior(const Shelf& shelf);

// Throws laxray::Error naming the first problem: non-positive or non-finite sizes, a camera that
// cannot image, non-convex footprints, not exactly one target, objects outside the shelf or
// overlapping each other (only objects whose height ranges overlap can), and for stacks: a
// support that is not another object, a cycle, a target off the floor or carrying something, a
// footprint not within its support's (unsupported), a top above the shelf.
void validate_scene(const Scene& scene);

// The paper's object families' shapes (box_footprint, regular_polygon_footprint) are in
// base/geometry.hpp.

}  // namespace laxray
