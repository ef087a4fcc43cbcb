#include "laxray/io/config_json.hpp"

#include <set>

#include "laxray/base/error.hpp"
#include "laxray/io/scene_io.hpp"

namespace laxray {

Json generator_config_to_json(const GeneratorConfig& c) {
  return Json{{"shelf", shelf_to_json(c.shelf)},
              {"camera", camera_to_json(c.camera)},
              {"blade_thickness", c.blade_thickness},
              {"target_contact", target_contact_name(c.target_contact)},
              {"occluders", c.occluders},
              {"cylinder_probability", c.cylinder_probability},
              {"cuboid_side_min", c.cuboid_side_min},
              {"cuboid_side_max", c.cuboid_side_max},
              {"cuboid_height", c.cuboid_height},
              {"cylinder_radius_min", c.cylinder_radius_min},
              {"cylinder_radius_max", c.cylinder_radius_max},
              {"cylinder_height_min", c.cylinder_height_min},
              {"cylinder_height_max", c.cylinder_height_max},
              {"cylinder_sides", c.cylinder_sides},
              {"random_yaw", c.random_yaw},
              {"target_aspect_ratio", c.target_aspect_ratio},
              {"min_gap", c.min_gap},
              {"max_visible_fraction", c.max_visible_fraction},
              {"view_cone_probability", c.view_cone_probability},
              {"max_tries_per_object", c.max_tries_per_object},
              {"max_attempts", c.max_attempts}};
}

GeneratorConfig generator_config_from_json(const Json& j, const std::string& src) {
  if (!j.is_object()) throw Error(src + ": generator config must be a JSON object");
  GeneratorConfig c;
  const std::set<std::string> known = [] {
    std::set<std::string> k;
    // keep the JSON alive: a range-for over items() of a temporary dangles (before C++23)
    const Json defaults = generator_config_to_json(GeneratorConfig{});
    for (auto& [key, v] : defaults.items()) k.insert(key);
    return k;
  }();
  for (auto& [key, v] : j.items())
    if (!known.count(key)) throw Error(src + ": unknown generator key \"" + key + "\"");
  if (j.contains("shelf")) c.shelf = shelf_from_json(j["shelf"], src + ".shelf");
  if (j.contains("camera")) c.camera = camera_from_json(j["camera"], src + ".camera");
  c.blade_thickness = get_number_or(j, "blade_thickness", src, c.blade_thickness);
  if (j.contains("target_contact"))
    c.target_contact =
        parse_target_contact(get_string(j, "target_contact", src), src + ".target_contact");
  c.occluders = get_int_or(j, "occluders", src, c.occluders);
  c.cylinder_probability = get_number_or(j, "cylinder_probability", src, c.cylinder_probability);
  c.cuboid_side_min = get_number_or(j, "cuboid_side_min", src, c.cuboid_side_min);
  c.cuboid_side_max = get_number_or(j, "cuboid_side_max", src, c.cuboid_side_max);
  c.cuboid_height = get_number_or(j, "cuboid_height", src, c.cuboid_height);
  c.cylinder_radius_min = get_number_or(j, "cylinder_radius_min", src, c.cylinder_radius_min);
  c.cylinder_radius_max = get_number_or(j, "cylinder_radius_max", src, c.cylinder_radius_max);
  c.cylinder_height_min = get_number_or(j, "cylinder_height_min", src, c.cylinder_height_min);
  c.cylinder_height_max = get_number_or(j, "cylinder_height_max", src, c.cylinder_height_max);
  c.cylinder_sides = get_int_or(j, "cylinder_sides", src, c.cylinder_sides);
  if (j.contains("random_yaw")) {
    if (!j["random_yaw"].is_boolean()) throw Error(src + ".random_yaw must be true or false");
    c.random_yaw = j["random_yaw"].get<bool>();
  }
  c.target_aspect_ratio = get_number_or(j, "target_aspect_ratio", src, c.target_aspect_ratio);
  c.min_gap = get_number_or(j, "min_gap", src, c.min_gap);
  c.max_visible_fraction = get_number_or(j, "max_visible_fraction", src, c.max_visible_fraction);
  c.view_cone_probability = get_number_or(j, "view_cone_probability", src, c.view_cone_probability);
  c.max_tries_per_object = get_int_or(j, "max_tries_per_object", src, c.max_tries_per_object);
  c.max_attempts = get_int_or(j, "max_attempts", src, c.max_attempts);
  if (!(c.blade_thickness > 0)) throw Error(src + ".blade_thickness must be positive");
  return c;
}

NoiseModel noise_model_from_json(const Json& j, const std::string& src) {
  if (!j.is_object()) throw Error(src + " must be a JSON object");
  static const std::set<std::string> known = {"format",
                                              "description",
                                              "comment",
                                              "seed",
                                              "depth_sigma_base",
                                              "depth_sigma_quadratic",
                                              "dropout_edge_probability",
                                              "dropout_probability",
                                              "dropout_edge_radius",
                                              "dropout_edge_threshold",
                                              "merge_probability",
                                              "split_probability",
                                              "erode_pixels",
                                              "camera_position_sigma",
                                              "camera_angle_sigma_deg"};
  for (auto& [key, v] : j.items())
    if (!known.count(key)) throw Error(src + ": unknown noise key \"" + key + "\"");
  if (j.contains("format") && j["format"] != kNoiseFormat)
    throw Error(src + ": unknown format " + j["format"].dump() + " (expected " + kNoiseFormat +
                ")");
  NoiseModel m;
  if (j.contains("seed")) {
    const Json& s = j["seed"];
    if (!s.is_number_unsigned() && !(s.is_number_integer() && s.get<int64_t>() >= 0))
      throw Error(src + ".seed must be a non-negative integer");
    m.seed = s.get<uint64_t>();
  }
  auto nonneg = [&](const char* key, double& field, double max) {
    field = get_number_or(j, key, src, field);
    if (!(field >= 0 && field <= max))
      throw Error(src + "." + key + " must be in [0, " + Json(max).dump() + "] (got " +
                  Json(field).dump() + ")");
  };
  nonneg("depth_sigma_base", m.depth_sigma_base, 1.0);
  nonneg("depth_sigma_quadratic", m.depth_sigma_quadratic, 1.0);
  nonneg("dropout_edge_probability", m.dropout_edge_probability, 1.0);
  nonneg("dropout_probability", m.dropout_probability, 1.0);
  nonneg("dropout_edge_threshold", m.dropout_edge_threshold, 10.0);
  nonneg("merge_probability", m.merge_probability, 1.0);
  nonneg("split_probability", m.split_probability, 1.0);
  nonneg("camera_position_sigma", m.camera_position_sigma, 1.0);
  nonneg("camera_angle_sigma_deg", m.camera_angle_sigma_deg, 45.0);
  m.dropout_edge_radius = get_int_or(j, "dropout_edge_radius", src, m.dropout_edge_radius);
  if (m.dropout_edge_radius < 0 || m.dropout_edge_radius > 32)
    throw Error(src + ".dropout_edge_radius must be in [0, 32] pixels");
  m.erode_pixels = get_int_or(j, "erode_pixels", src, m.erode_pixels);
  if (m.erode_pixels < 0 || m.erode_pixels > 32)
    throw Error(src + ".erode_pixels must be in [0, 32] pixels");
  return m;
}

Json noise_model_to_json(const NoiseModel& m) {
  return Json{{"format", kNoiseFormat},
              {"seed", m.seed},
              {"depth_sigma_base", m.depth_sigma_base},
              {"depth_sigma_quadratic", m.depth_sigma_quadratic},
              {"dropout_edge_probability", m.dropout_edge_probability},
              {"dropout_probability", m.dropout_probability},
              {"dropout_edge_radius", m.dropout_edge_radius},
              {"dropout_edge_threshold", m.dropout_edge_threshold},
              {"merge_probability", m.merge_probability},
              {"split_probability", m.split_probability},
              {"erode_pixels", m.erode_pixels},
              {"camera_position_sigma", m.camera_position_sigma},
              {"camera_angle_sigma_deg", m.camera_angle_sigma_deg}};
}

}  // namespace laxray
