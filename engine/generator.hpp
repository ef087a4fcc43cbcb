#pragma once
// Seeded scene generation (paper §IV-A, §V): the target is placed first, then N occluders, each
// by rejection sampling without collision with the others, the target or the walls, and at
// least the blade thickness from the side walls. By default the target must start fully hidden
// from the camera; a whole scene is redrawn (bounded attempts) until it is.
//
// The stacked family (`stacked`, off by default; our task in the spirit of STAX-RAY, not a
// reproduction): the same draws with every occluder's footprint scaled (dense shelves), a share
// of the occluders resting on another object instead of the floor, and the scene seen by a
// camera above the stacks looking down into the shelf (docs/stacked.md, "The stacked
// generator"). Off, the generator's scenes and draws are the paper's, bit for bit.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "laxray/base/object_prior.hpp"
#include "laxray/base/options.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/engine/scene.hpp"

namespace laxray {

struct GeneratorConfig {
  Shelf shelf;
  Camera camera;
  double blade_thickness = 0.01;  // m; minimum clearance from the side walls
  // the scene's push rule at the target (SceneModel::target_contact; §V: carried)
  SceneModel::TargetContact target_contact = SceneModel::TargetContact::kCarried;
  int occluders = 4;

  // the occluders' families (§V): cuboids and cylinders (base/object_prior.hpp)
  ObjectPrior objects;
  bool random_yaw = false;  // the paper translates objects only; true draws yaw U(0, 2pi)

  double target_aspect_ratio = 1.0;  // height : width (see target_for_aspect_ratio)
  // minimum clearance between objects (m). 0 is the paper's rule (§IV-A: objects placed "such
  // that they do not collide"; §V states the blade-thickness clearance for the walls only); our
  // earlier protocol kept the blade thickness between objects too (0.01)
  double min_gap = 0.0;

  // occlusion: the target's visible fraction at t = 0 must not exceed this (0 = fully hidden)
  double max_visible_fraction = 0.0;
  // each occluder is placed in the target's view cone (in front of it, overlapping its line of
  // sight) with this probability, uniformly elsewhere otherwise. 0 is the paper's rule (§IV-A:
  // occluders "iteratively placed in the same manner", a random translation); our earlier
  // protocol used 0.5, which stacks occluders in front of the target
  double view_cone_probability = 0.0;

  int max_tries_per_object = 200;  // placements tried per object in one attempt
  int max_attempts = 2000;         // whole-scene attempts before giving up

  // the stacked family: off, every key below is unused
  bool stacked = false;
  // round(stacked_share * occluders) occluders rest on another occluder, the rest on the floor
  double stacked_share = 0.4;
  int stack_levels = 3;          // objects in one stack at most, the floor object included
  double stack_headroom = 0.05;  // m; every top at least this far below the shelf's top board
  // every occluder's drawn footprint scaled by this about its frame's origin (denser shelves);
  // heights stay the draw's
  double stacked_footprint_scale = 2.0;
  // the stacked scenes' camera: `camera` with its height, its distance in front of the opening
  // and its pitch replaced (above the stacks, looking down into the shelf)
  double stacked_camera_y = 0.34;        // m
  double stacked_camera_z = -0.45;       // m (negative: in front of the opening)
  double stacked_camera_pitch_deg = 20;  // degrees, positive looks down
};

// how many occluders of a scene rest on another: round(stacked_share * occluders) for the
// stacked family, 0 otherwise
int stacked_occluders(const GeneratorConfig& config);

// the camera of a config's scenes: `camera`, or for the stacked family `camera` with the
// stacked_camera_* values in place of its position's y and z and its pitch
Camera scene_camera(const GeneratorConfig& config);

// How crowded a scene's floor is (measures of the stacked family's density; privileged: reads
// the scene). Lateral room is what lateral pushes can use: the usable width (the interior less
// the blade thickness at each side wall) minus the union of the x-extents of the floor objects
// that cross a slice of constant z.
struct FloorCrowding {
  double floor_fill = 0;       // floor objects' footprint area / the interior's floor area
  double target_row_room = 0;  // m; lateral room of the slice band the target spans in z
  double front_room_min = 0;   // m; the least lateral room of the slices in front of the target
  double front_room_mean = 0;  // m; its mean over those slices (1 mm apart)
  int stacked = 0;             // objects resting on another object
  int max_level = 0;           // the highest stack level (0: everything on the floor)
};
FloorCrowding floor_crowding(const Scene& scene);

// the generator's options: every scalar key of a scenario's "generator" object (the shelf and
// the camera are objects of their own, io/scene_io.hpp); generate_scene validates through it
const OptionTable<GeneratorConfig>& generator_option_table();

// One occluder as a draw makes it: one or more convex pieces (footprints in a common frame,
// CCW) extruded to one height, placed together by one translation (and one yaw), touching where
// they share edges. One piece is a convex object; several make a non-convex one (a convex
// partition: each piece is its own object of the scene, of one colour, and a push moves only
// the pieces its chain meets).
struct OccluderShape {
  ObjectKind kind = ObjectKind::kCuboid;
  std::vector<std::vector<Vec2>> pieces;
  double height = 0;
};
// Draws one occluder's shape from the generator's stream (the default: config.objects, the
// paper's cuboids and cylinders). A draw must consume the stream deterministically.
using OccluderDraw = std::function<OccluderShape(const GeneratorConfig&, Rng&)>;

// the paper's families (§V): a cylinder (regular n-gon) with config.objects.cylinder_probability,
// else a square cuboid
OccluderShape draw_paper_occluder(const GeneratorConfig& config, Rng& rng);

// Generate a scene from (config, seed). Deterministic: the same inputs give the same scene on
// any machine. Throws laxray::Error when the request cannot be met within max_attempts.
Scene generate_scene(const GeneratorConfig& config, uint64_t seed);
// the same with occluders of another family (tools/random_footprints.hpp: random extruded
// convex and non-convex footprints); draw_paper_occluder gives generate_scene's scenes exactly
Scene generate_scene(const GeneratorConfig& config, uint64_t seed, const OccluderDraw& draw);

}  // namespace laxray
