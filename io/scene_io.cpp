#include "laxray/io/scene_io.hpp"

#include "laxray/base/error.hpp"
#include "laxray/io/atomic_file.hpp"

namespace laxray {

Json camera_to_json(const Camera& c) {
  return Json{{"width", c.width},
              {"height", c.height},
              {"fx", c.fx},
              {"fy", c.fy},
              {"cx", c.cx},
              {"cy", c.cy},
              {"position", c.position},
              {"yaw_deg", c.yaw_deg},
              {"pitch_deg", c.pitch_deg}};
}

Camera camera_from_json(const Json& j, const std::string& path) {
  Camera c;
  c.width = get_int(j, "width", path);
  c.height = get_int(j, "height", path);
  c.fx = get_number(j, "fx", path);
  c.fy = get_number(j, "fy", path);
  c.cx = get_number(j, "cx", path);
  c.cy = get_number(j, "cy", path);
  const Json& p = require_key(j, "position", path);
  if (!p.is_array() || p.size() != 3) throw Error(path + ".position must be an array of 3 numbers");
  for (int k = 0; k < 3; ++k) c.position[k] = as_number(p[k], path + ".position");
  c.yaw_deg = get_number_or(j, "yaw_deg", path, 0.0);
  c.pitch_deg = get_number_or(j, "pitch_deg", path, 0.0);
  return c;
}

Json shelf_to_json(const Shelf& s) {
  return Json{{"width", s.width},
              {"depth", s.depth},
              {"height", s.height},
              {"wall_thickness", s.wall_thickness}};
}

Shelf shelf_from_json(const Json& j, const std::string& path) {
  Shelf s;
  s.width = get_number(j, "width", path);
  s.depth = get_number(j, "depth", path);
  s.height = get_number(j, "height", path);
  s.wall_thickness = get_number(j, "wall_thickness", path);
  return s;
}

Json scene_to_json(const Scene& scene) {
  const SceneModel& m = scene.model;
  Json objects = Json::array();
  for (size_t i = 0; i < m.object_count(); ++i) {
    Json fp = Json::array();
    const PolygonView v = m.local_footprint(i);
    for (size_t k = 0; k < v.n; ++k) fp.push_back({v.v[k].x, v.v[k].z});
    Json o = {{"kind", object_kind_name(m.kind[i])},
              {"footprint", fp},
              {"height", m.height[i]},
              {"color", {m.color[i][0], m.color[i][1], m.color[i][2]}},
              {"pose", {scene.state.x[i], scene.state.z[i], scene.state.yaw[i]}}};
    // written only for a stacked object, so flat scenes' files are what they always were
    if (support_of(scene.state, i) >= 0) o["support"] = support_of(scene.state, i);
    objects.push_back(o);
  }
  return Json{{"format", kSceneFormat},
              {"shelf", shelf_to_json(m.shelf)},
              {"camera", camera_to_json(m.camera)},
              {"blade_thickness", m.blade_thickness},
              {"target_contact", target_contact_name(m.target_contact)},
              {"objects", objects}};
}

namespace {

ObjectKind parse_kind(const std::string& s, const std::string& path) {
  if (s == "target") return ObjectKind::kTarget;
  if (s == "cuboid") return ObjectKind::kCuboid;
  if (s == "cylinder") return ObjectKind::kCylinder;
  if (s == "polygon") return ObjectKind::kPolygon;
  throw Error(path + " has unknown kind \"" + s + "\" (target, cuboid, cylinder, polygon)");
}

}  // namespace

Scene scene_from_json(const Json& j, const std::string& source) {
  if (!j.is_object()) throw Error(source + ": a scene file must hold a JSON object");
  const std::string format = get_string(j, "format", source);
  if (format != kSceneFormat)
    throw Error(source + ": unknown format \"" + format + "\" (expected " + kSceneFormat + ")");
  Scene scene;
  SceneModel& m = scene.model;
  m.shelf = shelf_from_json(require_key(j, "shelf", source), source + ".shelf");
  m.camera = camera_from_json(require_key(j, "camera", source), source + ".camera");
  m.blade_thickness = get_number(j, "blade_thickness", source);
  // optional: files written before the key existed meant "stops"; a missing key is the paper's
  if (j.contains("target_contact"))
    m.target_contact =
        parse_target_contact(get_string(j, "target_contact", source), source + ".target_contact");
  const Json& objects = require_key(j, "objects", source);
  if (!objects.is_array()) throw Error(source + ".objects must be an array");
  if (objects.size() > 250) throw Error(source + ".objects holds more than 250 objects");
  for (size_t i = 0; i < objects.size(); ++i) {
    const std::string path = source + ".objects[" + std::to_string(i) + "]";
    const Json& o = objects[i];
    const ObjectKind kind = parse_kind(get_string(o, "kind", path), path + ".kind");
    const Json& fp = require_key(o, "footprint", path);
    if (!fp.is_array() || fp.size() < 3 || fp.size() > Prism::kMaxSides)
      throw Error(path + ".footprint must be an array of 3 to 64 [x, z] points");
    std::vector<Vec2> pts;
    for (size_t k = 0; k < fp.size(); ++k) {
      if (!fp[k].is_array() || fp[k].size() != 2)
        throw Error(path + ".footprint[" + std::to_string(k) + "] must be [x, z]");
      pts.push_back(
          {as_number(fp[k][0], path + ".footprint"), as_number(fp[k][1], path + ".footprint")});
    }
    const double height = get_number(o, "height", path);
    const Json& col = require_key(o, "color", path);
    std::array<uint8_t, 3> rgb{};
    if (!col.is_array() || col.size() != 3) throw Error(path + ".color must be [r, g, b]");
    for (int k = 0; k < 3; ++k) {
      if (!col[k].is_number_integer() || col[k].get<int64_t>() < 0 || col[k].get<int64_t>() > 255)
        throw Error(path + ".color entries must be integers in [0, 255]");
      rgb[k] = static_cast<uint8_t>(col[k].get<int>());
    }
    const Json& pose = require_key(o, "pose", path);
    if (!pose.is_array() || pose.size() != 3) throw Error(path + ".pose must be [x, z, yaw]");
    m.add_object(kind, pts, height, rgb);
    scene.state.x.push_back(as_number(pose[0], path + ".pose"));
    scene.state.z.push_back(as_number(pose[1], path + ".pose"));
    scene.state.yaw.push_back(as_number(pose[2], path + ".pose"));
    // optional: the index of the object it rests on; absent: the floor
    if (o.contains("support")) {
      const Json& k = o["support"];
      if (!k.is_number_integer() || k.get<int64_t>() < 0 ||
          k.get<int64_t>() >= static_cast<int64_t>(objects.size()))
        throw Error(path + ".support must be the index of another object (0 to " +
                    std::to_string(objects.size() - 1) + ")");
      scene.state.support.resize(objects.size(), -1);
      scene.state.support[i] = static_cast<int32_t>(k.get<int64_t>());
    }
  }
  try {
    validate_scene(scene);
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
  return scene;
}

Scene read_scene_file(const std::string& path) {
  return scene_from_json(read_json_file(path), path);
}

Scene read_scene_text(const std::string& text, const std::string& source) {
  return scene_from_json(parse_json_text(text, source), source);
}

void write_scene_file(const Scene& scene, const std::string& path) {
  write_file_atomic(path, scene_to_json(scene).dump(1) + "\n");
}

}  // namespace laxray
