#include "laxray/engine/generator.hpp"

#include <cmath>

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
                 "whole-scene attempts before giving up");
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

// Place objects one at a time into a scene under construction.
struct Placer {
  const GeneratorConfig& config;
  Scene& scene;
  Rng& rng;
  std::vector<Vec2> world;  // world footprints of the placed objects, flat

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
    if (config.random_yaw) {
      const double a = rng.uniform(0, 2 * M_PI), c = std::cos(a), s = std::sin(a);
      for (auto& fp : pieces)
        for (Vec2& p : fp) p = {c * p.x - s * p.z, s * p.x + c * p.z};
    }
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
        const double cz = config.camera.position[2], cx = config.camera.position[0];
        z = rng.uniform(in.min_z - fb.min_z, std::max(in.min_z - fb.min_z, tz - 0.02));
        const double f = (z - cz) / (tz - cz);
        const double half = 0.5 * std::max(fb.max_x - fb.min_x, 0.05);
        x = cx + f * (tx - cx) + rng.uniform(-half, half);
      } else {
        x = rng.uniform(in.min_x - fb.min_x, in.max_x - fb.max_x);
        z = rng.uniform(in.min_z - fb.min_z, in.max_z - fb.max_z);
      }
      if (!fits(pieces, x, z, out)) continue;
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
        // footprints are stored already rotated, so the pose keeps yaw 0
        for (const Vec2& p : local) world.push_back({x + centre.x + p.x, z + centre.z + p.z});
      }
      return true;
    }
    return false;
  }
};

}  // namespace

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
  for (int attempt = 0; attempt < config.max_attempts; ++attempt) {
    Rng rng(stream_key(seed, {static_cast<uint64_t>(attempt)}));
    Scene scene;
    scene.model.shelf = config.shelf;
    scene.model.camera = config.camera;
    scene.model.blade_thickness = config.blade_thickness;
    scene.model.target_contact = config.target_contact;
    Placer placer{config, scene, rng, {}};
    bool ok = placer.place(ObjectKind::kTarget, {box_footprint(target.width, target.depth)},
                           target.height, kTargetColor, false);
    for (int i = 0; ok && i < config.occluders; ++i) {
      const bool cone = rng.uniform() < config.view_cone_probability;
      const auto color = kPalette[rng.uniform_int(0, 9)];
      OccluderShape shape = draw(config, rng);
      if (shape.pieces.empty() || !(shape.height > 0))
        throw Error("generator: an occluder draw returned no pieces or a non-positive height");
      ok = placer.place(shape.kind, std::move(shape.pieces), shape.height, color, cone);
    }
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
