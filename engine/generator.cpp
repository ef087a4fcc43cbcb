#include "laxray/engine/generator.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "laxray/base/error.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/engine/renderer.hpp"

namespace laxray {

const OptionTable<GeneratorConfig>& generator_option_table() {
  using G = GeneratorConfig;
  using C = SceneModel::TargetContact;
  static const OptionTable<G> table = [] {
    OptionTable<G> t;
    t.real("blade_thickness", &G::blade_thickness, above(0),
           "m; the blade, and the least clearance from the side walls")
        .choice("target_contact", &G::target_contact,
                {{"carried", C::kCarried}, {"stops", C::kStops}},
                "a chain that meets the target carries it (the paper's FOSS) or stops")
        .integer("occluders", &G::occluders, closed(0, 200), "occluders per scene")
        .include(&G::objects, object_prior_table())
        .flag("random_yaw", &G::random_yaw,
              "draw each object's yaw U(0, 2 pi) (the paper translates objects only)")
        .real("target_aspect_ratio", &G::target_aspect_ratio, above(0),
              "the target's height : width (target_for_aspect_ratio)")
        .real("min_gap", &G::min_gap, at_least(0),
              "m; least clearance between objects (0: the paper's rule)")
        .real("max_visible_fraction", &G::max_visible_fraction, closed(0, 1),
              "the target's visible fraction at t = 0 must not exceed this (0: fully hidden)")
        .real("view_cone_probability", &G::view_cone_probability, closed(0, 1),
              "chance that an occluder is placed in the target's view cone (0: the paper's rule)")
        .integer("max_tries_per_object", &G::max_tries_per_object, closed(1, 2147483647),
                 "placements tried per object in one attempt")
        .integer("max_attempts", &G::max_attempts, closed(1, 2147483647),
                 "whole-scene attempts before giving up")
        .flag("stacked", &G::stacked,
              "the stacked family: scaled footprints, a share of the occluders on another "
              "object, the stacked camera (docs/stacked.md; false: the paper's world)")
        .real("stacked_share", &G::stacked_share, closed(0, 1),
              "stacked: round(share * occluders) occluders rest on another occluder")
        .integer("stack_levels", &G::stack_levels, closed(1, 10),
                 "stacked: objects in one stack at most, the floor object included")
        .real("stack_headroom", &G::stack_headroom, at_least(0),
              "stacked: m; every top at least this far below the shelf's top board")
        .real("stacked_footprint_scale", &G::stacked_footprint_scale, closed(0.1, 10),
              "stacked: every occluder's drawn footprint scaled by this (heights kept)")
        .real("stacked_camera_y", &G::stacked_camera_y, above(0),
              "stacked: m; the camera's height (replaces camera.position[1])")
        .real("stacked_camera_z", &G::stacked_camera_z, closed(-10, 0),
              "stacked: m; the camera's z, in front of the opening (replaces camera.position[2])")
        .real("stacked_camera_pitch_deg", &G::stacked_camera_pitch_deg, closed(-89, 89),
              "stacked: degrees; the camera's pitch, positive looks down (replaces "
              "camera.pitch_deg)");
    return t;
  }();
  return table;
}

namespace {

// occluder colours: no greens, so the target stays the only green object (HSV segmentation)
const std::array<uint8_t, 3> kPalette[] = {
    {200, 60, 50},   {60, 90, 200}, {220, 160, 40}, {150, 70, 160},  {90, 90, 90},
    {230, 120, 150}, {120, 80, 40}, {60, 170, 200}, {240, 230, 210}, {200, 100, 20}};
const std::array<uint8_t, 3> kTargetColor = {30, 200, 60};

void check_config(const GeneratorConfig& c) {
  generator_option_table().validate(c, "generator");
}

// one occluder from the draw, checked; the stacked family scales its footprint
OccluderShape draw_occluder(const GeneratorConfig& config, const OccluderDraw& draw, Rng& rng) {
  OccluderShape shape = draw(config, rng);
  if (shape.pieces.empty() || !(shape.height > 0))
    throw Error("generator: an occluder draw returned no pieces or a non-positive height");
  if (config.stacked)
    for (auto& fp : shape.pieces)
      for (Vec2& p : fp)
        p = {p.x * config.stacked_footprint_scale, p.z * config.stacked_footprint_scale};
  return shape;
}

// Place objects one at a time into a scene under construction.
struct Placer {
  const GeneratorConfig& config;
  Scene& scene;
  Rng& rng;
  std::vector<Vec2> world;   // world footprints of the placed objects, flat
  std::vector<double> base;  // (placed objects) m, bottom heights

  // true when the pieces, translated by (x, z), lie inside the interior (the blade thickness
  // from the side walls) and min_gap from every placed object; `out` gets them, flat
  bool fits(const std::vector<std::vector<Vec2>>& pieces, double x, double z,
            std::vector<Vec2>& out) const {
    out.clear();
    for (const auto& fp : pieces)
      for (const Vec2& p : fp) out.push_back({x + p.x, z + p.z});
    const Box2 b = polygon_bounds({out.data(), out.size()});
    const Box2 in = shelf_interior(config.shelf);
    const double side = config.blade_thickness;
    if (b.min_x < in.min_x + side || b.max_x > in.max_x - side || b.min_z < in.min_z ||
        b.max_z > in.max_z)
      return false;
    const SceneModel& m = scene.model;
    size_t offset = 0;
    for (const auto& fp : pieces) {
      const PolygonView piece{out.data() + offset, fp.size()};
      offset += fp.size();
      for (size_t i = 0; i < m.object_count(); ++i) {
        const PolygonView other{world.data() + m.footprint_offset[i], m.footprint_count[i]};
        if (polygons_separation(piece, other) < config.min_gap + 1e-9) return false;
      }
    }
    return true;
  }

  // try to place a shape (its pieces by one translation); the x range is either the whole
  // interior or the target's cone. Each piece becomes an object, its footprint centred on its
  // vertex mean and its pose the shape's translation plus that centre.
  bool place(ObjectKind kind, std::vector<std::vector<Vec2>> pieces, double height,
             std::array<uint8_t, 3> color, bool in_cone) {
    turn(pieces);
    std::vector<Vec2> all;
    for (const auto& fp : pieces) all.insert(all.end(), fp.begin(), fp.end());
    const Box2 fb = polygon_bounds({all.data(), all.size()});
    const Box2 in = shelf_interior(config.shelf);
    std::vector<Vec2> out;
    for (int t = 0; t < config.max_tries_per_object; ++t) {
      double x, z;
      if (in_cone && scene.model.target >= 0) {
        // in front of the target, on the camera's line of sight to it (x interpolated between
        // the camera and the target), jittered by the target's half width
        const int ti = scene.model.target;
        const double tz = scene.state.z[ti], tx = scene.state.x[ti];
        const double cz = scene.model.camera.position[2], cx = scene.model.camera.position[0];
        z = rng.uniform(in.min_z - fb.min_z, std::max(in.min_z - fb.min_z, tz - 0.02));
        const double f = (z - cz) / (tz - cz);
        const double half = 0.5 * std::max(fb.max_x - fb.min_x, 0.05);
        x = cx + f * (tx - cx) + rng.uniform(-half, half);
      } else {
        x = rng.uniform(in.min_x - fb.min_x, in.max_x - fb.max_x);
        z = rng.uniform(in.min_z - fb.min_z, in.max_z - fb.max_z);
      }
      if (!fits(pieces, x, z, out)) continue;
      add(kind, pieces, height, color, x, z, -1, 0.0);
      return true;
    }
    return false;
  }

  // the shape's yaw U(0, 2 pi) when random_yaw is on (one draw), else nothing drawn
  void turn(std::vector<std::vector<Vec2>>& pieces) {
    if (!config.random_yaw) return;
    const double a = rng.uniform(0, 2 * M_PI), c = std::cos(a), s = std::sin(a);
    for (auto& fp : pieces)
      for (Vec2& p : fp) p = {c * p.x - s * p.z, s * p.x + c * p.z};
  }

  // Add a placed shape: each piece becomes an object, its footprint centred on its vertex mean
  // and its pose the shape's translation plus that centre; it rests on `support` (-1: the
  // floor) with its bottom at `bottom`. The flat generator keeps SceneState.support empty.
  void add(ObjectKind kind, const std::vector<std::vector<Vec2>>& pieces, double height,
           std::array<uint8_t, 3> color, double x, double z, int support, double bottom) {
    for (const auto& fp : pieces) {
      // one piece: its own frame is the shape's, as the paper's families are centred already
      Vec2 centre{0, 0};
      if (pieces.size() > 1) {
        for (const Vec2& p : fp) centre = {centre.x + p.x, centre.z + p.z};
        centre = {centre.x / fp.size(), centre.z / fp.size()};
      }
      std::vector<Vec2> local;
      for (const Vec2& p : fp) local.push_back({p.x - centre.x, p.z - centre.z});
      scene.model.add_object(kind, local, height, color);
      scene.state.x.push_back(x + centre.x);
      scene.state.z.push_back(z + centre.z);
      scene.state.yaw.push_back(0.0);
      if (config.stacked) scene.state.support.push_back(support);
      base.push_back(bottom);
      // footprints are stored already rotated, so the pose keeps yaw 0
      for (const Vec2& p : local) world.push_back({x + centre.x + p.x, z + centre.z + p.z});
    }
  }

  // The stacked family: true when the pieces, translated by (x, z), lie within the top face of
  // object `support` and min_gap from every other placed object whose height range meets
  // [bottom, bottom + height] (touching ranges count: only the support itself may touch)
  bool fits_on(const std::vector<std::vector<Vec2>>& pieces, double x, double z, size_t support,
               double bottom, double height, std::vector<Vec2>& out) const {
    out.clear();
    for (const auto& fp : pieces)
      for (const Vec2& p : fp) out.push_back({x + p.x, z + p.z});
    const SceneModel& m = scene.model;
    const PolygonView top{world.data() + m.footprint_offset[support], m.footprint_count[support]};
    size_t offset = 0;
    for (const auto& fp : pieces) {
      const PolygonView piece{out.data() + offset, fp.size()};
      offset += fp.size();
      if (!polygon_within(piece, top, 0.0)) return false;
      for (size_t i = 0; i < m.object_count(); ++i) {
        if (i == support || base[i] > bottom + height + 1e-9 ||
            base[i] + m.height[i] < bottom - 1e-9)
          continue;
        const PolygonView other{world.data() + m.footprint_offset[i], m.footprint_count[i]};
        if (polygons_separation(piece, other) < config.min_gap + 1e-9) return false;
      }
    }
    return true;
  }

  // The stacked family: place one occluder on another. Each try draws a support (uniformly
  // among the occluders below the level cap), a shape, and a translation keeping the shape's
  // bounds within the support's; the try holds when the top stays stack_headroom under the top
  // board and fits_on accepts it.
  bool place_on_other(const OccluderDraw& draw, std::array<uint8_t, 3> color) {
    const SceneModel& m = scene.model;
    std::vector<size_t> supports;
    for (size_t i = 0; i < m.object_count(); ++i)
      if (m.kind[i] != ObjectKind::kTarget && stack_level(scene.state, i) + 1 < config.stack_levels)
        supports.push_back(i);
    if (supports.empty()) return false;
    std::vector<Vec2> out, all;
    for (int t = 0; t < config.max_tries_per_object; ++t) {
      const size_t k = supports[static_cast<size_t>(
          rng.uniform_int(0, static_cast<int64_t>(supports.size()) - 1))];
      OccluderShape shape = draw_occluder(config, draw, rng);
      turn(shape.pieces);
      const double bottom = base[k] + m.height[k];
      if (bottom + shape.height > config.shelf.height - config.stack_headroom) continue;
      all.clear();
      for (const auto& fp : shape.pieces) all.insert(all.end(), fp.begin(), fp.end());
      const Box2 fb = polygon_bounds({all.data(), all.size()});
      const Box2 sb = polygon_bounds({world.data() + m.footprint_offset[k], m.footprint_count[k]});
      if (fb.max_x - fb.min_x > sb.max_x - sb.min_x || fb.max_z - fb.min_z > sb.max_z - sb.min_z)
        continue;
      const double x = rng.uniform(sb.min_x - fb.min_x, sb.max_x - fb.max_x);
      const double z = rng.uniform(sb.min_z - fb.min_z, sb.max_z - fb.max_z);
      if (!fits_on(shape.pieces, x, z, k, bottom, shape.height, out)) continue;
      add(shape.kind, shape.pieces, shape.height, color, x, z, static_cast<int>(k), bottom);
      return true;
    }
    return false;
  }
};

}  // namespace

int stacked_occluders(const GeneratorConfig& config) {
  return config.stacked ? static_cast<int>(std::lround(config.stacked_share * config.occluders))
                        : 0;
}

Camera scene_camera(const GeneratorConfig& config) {
  Camera c = config.camera;
  if (!config.stacked) return c;
  c.position[1] = config.stacked_camera_y;
  c.position[2] = config.stacked_camera_z;
  c.pitch_deg = config.stacked_camera_pitch_deg;
  return c;
}

FloorCrowding floor_crowding(const Scene& scene) {
  const SceneModel& m = scene.model;
  const SceneState& s = scene.state;
  std::vector<Vec2> world;
  world_footprints(m, s, world);
  const Box2 in = shelf_interior(m.shelf);
  const double usable = in.max_x - in.min_x - 2 * m.blade_thickness;
  FloorCrowding c;
  // the floor objects' bounds and areas; the stacked ones counted
  std::vector<Box2> floor;
  double area = 0;
  for (size_t i = 0; i < m.object_count(); ++i) {
    const PolygonView fp{world.data() + m.footprint_offset[i], m.footprint_count[i]};
    if (support_of(s, i) >= 0) {
      ++c.stacked;
      c.max_level = std::max(c.max_level, stack_level(s, i));
      continue;
    }
    floor.push_back(polygon_bounds(fp));
    area += polygon_area(fp);
  }
  c.floor_fill = area / ((in.max_x - in.min_x) * (in.max_z - in.min_z));
  // usable width minus the union of the x-extents of the floor objects meeting [z0, z1]
  auto room = [&](double z0, double z1) {
    std::vector<std::pair<double, double>> spans;
    for (const Box2& b : floor)
      if (b.min_z <= z1 && b.max_z >= z0) spans.push_back({b.min_x, b.max_x});
    std::sort(spans.begin(), spans.end());
    double covered = 0, lo = -INFINITY, hi = -INFINITY;
    for (const auto& [a, b] : spans) {
      if (a > hi) {
        covered += hi - lo > 0 ? hi - lo : 0;
        lo = a;
        hi = b;
      } else {
        hi = std::max(hi, b);
      }
    }
    covered += hi - lo > 0 ? hi - lo : 0;
    return usable - covered;
  };
  const size_t t = static_cast<size_t>(m.target);
  const Box2 tb = polygon_bounds({world.data() + m.footprint_offset[t], m.footprint_count[t]});
  c.target_row_room = room(tb.min_z, tb.max_z);
  // slices 1 mm apart in front of the target (none: nothing is in front of it)
  double sum = 0;
  int slices = 0;
  c.front_room_min = usable;
  for (double z = in.min_z + 0.0005; z < tb.min_z; z += 0.001, ++slices) {
    const double r = room(z, z);
    c.front_room_min = std::min(c.front_room_min, r);
    sum += r;
  }
  c.front_room_mean = slices > 0 ? sum / slices : usable;
  return c;
}

OccluderShape draw_paper_occluder(const GeneratorConfig& config, Rng& rng) {
  OccluderShape shape;
  if (rng.uniform() < config.objects.cylinder_probability) {
    const double r =
        rng.uniform(config.objects.cylinder_radius_min, config.objects.cylinder_radius_max);
    shape.height =
        rng.uniform(config.objects.cylinder_height_min, config.objects.cylinder_height_max);
    shape.kind = ObjectKind::kCylinder;
    shape.pieces.push_back(regular_polygon_footprint(r, config.objects.cylinder_sides));
  } else {
    const double a = rng.uniform(config.objects.cuboid_side_min, config.objects.cuboid_side_max);
    shape.kind = ObjectKind::kCuboid;
    shape.height = config.objects.cuboid_height;
    shape.pieces.push_back(box_footprint(a, a));
  }
  return shape;
}

Scene generate_scene(const GeneratorConfig& config, uint64_t seed) {
  return generate_scene(config, seed, draw_paper_occluder);
}

Scene generate_scene(const GeneratorConfig& config, uint64_t seed, const OccluderDraw& draw) {
  check_config(config);
  const TargetShape target = target_for_aspect_ratio(config.target_aspect_ratio);
  // the stacked family: how many occluders rest on another (at least one must be on the floor)
  const int on_others = stacked_occluders(config);
  if (on_others > 0 && on_others >= config.occluders)
    throw Error("generator.stacked_share: " + std::to_string(on_others) + " of " +
                std::to_string(config.occluders) +
                " occluders on others leaves none on the floor to rest on");
  if (on_others > 0 && config.stack_levels < 2)
    throw Error("generator.stack_levels: 1 level holds no object on another (stacked_share " +
                std::to_string(config.stacked_share) + " asks for " + std::to_string(on_others) +
                ")");
  for (int attempt = 0; attempt < config.max_attempts; ++attempt) {
    Rng rng(stream_key(seed, {static_cast<uint64_t>(attempt)}));
    Scene scene;
    scene.model.shelf = config.shelf;
    scene.model.camera = scene_camera(config);
    scene.model.blade_thickness = config.blade_thickness;
    scene.model.target_contact = config.target_contact;
    Placer placer{config, scene, rng, {}, {}};
    bool ok = placer.place(ObjectKind::kTarget, {box_footprint(target.width, target.depth)},
                           target.height, kTargetColor, false);
    // the floor occluders (every occluder in the flat world), then the stacked ones
    for (int i = 0; ok && i < config.occluders - on_others; ++i) {
      const bool cone = rng.uniform() < config.view_cone_probability;
      const auto color = kPalette[rng.uniform_int(0, 9)];
      OccluderShape shape = draw_occluder(config, draw, rng);
      ok = placer.place(shape.kind, std::move(shape.pieces), shape.height, color, cone);
    }
    for (int i = 0; ok && i < on_others; ++i)
      ok = placer.place_on_other(draw, kPalette[rng.uniform_int(0, 9)]);
    if (!ok) continue;
    validate_scene(scene);
    // occlusion requirement, with the exact definition the renderer reports: only the target's
    // rectangle can hold its pixels, so only its tiles are traced (the same packets, so the
    // same pixels, as a full render; the rest stays background)
    Renderer renderer(scene.model);
    renderer.set_state(scene.state);
    Frame frame;
    frame.width = scene.model.camera.width;
    frame.height = scene.model.camera.height;
    frame.depth.assign(static_cast<size_t>(frame.width) * frame.height, 0.0f);
    frame.seg.assign(frame.depth.size(), kSegBackground);
    renderer.render_regions(frame, {object_pixel_rect(scene.model, scene.state,
                                                      static_cast<size_t>(scene.model.target))});
    if (target_visible_fraction(scene.model, scene.state, frame) <= config.max_visible_fraction)
      return scene;
  }
  throw Error("generator: could not place the target and " + std::to_string(config.occluders) +
              " occluders (target hidden to at most " +
              std::to_string(config.max_visible_fraction) + ") in " +
              std::to_string(config.max_attempts) +
              " attempts; use fewer or smaller objects or relax max_visible_fraction");
}

}  // namespace laxray
