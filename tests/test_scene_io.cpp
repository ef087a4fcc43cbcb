// Scene files: every key is documented by scenarios/scene.schema.json, bad inputs are errors
// naming the field, and values survive a write/read exactly.
#include <stdlib.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "laxray/base/error.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/io/scene_io.hpp"

using namespace laxray;

namespace {

struct TempDir {
  std::string path;
  TempDir() {
    char name[] = "/tmp/laxray_io_XXXXXX";
    REQUIRE(::mkdtemp(name) != nullptr);
    path = name;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

Json load_schema() {
  return read_json_file(std::string(LAXRAY_SOURCE_DIR) + "/scenarios/scene.schema.json");
}

// follow local "$ref": "#/$defs/<name>" references
const Json& resolve(const Json& root, const Json& node) {
  const Json* n = &node;
  while (n->contains("$ref")) {
    const std::string ref = (*n)["$ref"].get<std::string>();
    const std::string prefix = "#/$defs/";
    REQUIRE(ref.rfind(prefix, 0) == 0);
    n = &root["$defs"].at(ref.substr(prefix.size()));
  }
  return *n;
}

bool type_matches(const Json& value, const std::string& type) {
  if (type == "object") return value.is_object();
  if (type == "array") return value.is_array();
  if (type == "string") return value.is_string();
  if (type == "integer") return value.is_number_integer();
  if (type == "number") return value.is_number();
  if (type == "boolean") return value.is_boolean();
  return false;
}

// A cheap structural check (no validator library): every key and element of `value` is
// described by the schema node, has the documented type, and required keys are present.
// `covered` collects "<schema path>.<key>" of every documented key that was seen.
void check_described(const Json& root, const Json& value, const Json& node,
                     const std::string& where, std::set<std::string>& covered) {
  INFO("at " << where);
  const Json& s = resolve(root, node);
  CHECK((node.contains("description") || s.contains("description")));
  if (s.contains("type")) CHECK(type_matches(value, s["type"].get<std::string>()));
  if (s.contains("const")) CHECK(value == s["const"]);
  if (s.contains("enum")) {
    bool found = false;
    for (const Json& e : s["enum"]) found = found || e == value;
    CHECK(found);
  }
  if (value.is_object()) {
    REQUIRE(s.contains("properties"));
    CHECK(s.value("additionalProperties", true) == false);
    for (auto& [key, v] : value.items()) {
      INFO("key " << key);
      REQUIRE(s["properties"].contains(key));
      covered.insert(where + "." + key);
      check_described(root, v, s["properties"][key], where + "." + key, covered);
    }
    if (s.contains("required"))
      for (const Json& r : s["required"]) CHECK(value.contains(r.get<std::string>()));
  } else if (value.is_array()) {
    if (s.contains("minItems")) CHECK(value.size() >= s["minItems"].get<size_t>());
    if (s.contains("maxItems")) CHECK(value.size() <= s["maxItems"].get<size_t>());
    for (size_t i = 0; i < value.size(); ++i) {
      const std::string at = where + "[" + std::to_string(i) + "]";
      if (s.contains("prefixItems") && i < s["prefixItems"].size()) {
        check_described(root, value[i], s["prefixItems"][i], at, covered);
      } else {
        REQUIRE(s.contains("items"));
        REQUIRE(s["items"].is_object());
        check_described(root, value[i], s["items"], where + "[]", covered);
      }
    }
  } else if (value.is_number()) {
    if (s.contains("minimum")) CHECK(value.get<double>() >= s["minimum"].get<double>());
    if (s.contains("maximum")) CHECK(value.get<double>() <= s["maximum"].get<double>());
    if (s.contains("exclusiveMinimum"))
      CHECK(value.get<double>() > s["exclusiveMinimum"].get<double>());
  }
}

// every documented key of an object schema, as "<where>.<key>", for the coverage check
void documented_keys(const Json& root, const Json& node, const std::string& where,
                     std::set<std::string>& out) {
  const Json& s = resolve(root, node);
  if (s.contains("properties"))
    for (auto& [key, v] : s["properties"].items()) {
      out.insert(where + "." + key);
      documented_keys(root, v, where + "." + key, out);
    }
  if (s.contains("items") && s["items"].is_object())
    documented_keys(root, s["items"], where + "[]", out);
}

Json base_scene() {
  Scene s;
  s.model.add_object(ObjectKind::kTarget, box_footprint(0.07, 0.07), 0.07, {30, 200, 60});
  s.model.add_object(ObjectKind::kCuboid, box_footprint(0.04, 0.04), 0.1, {200, 60, 50});
  s.model.add_object(ObjectKind::kPolygon, {{0, 0}, {0.03, 0}, {0, 0.03}}, 0.15, {60, 90, 200});
  s.state = {{0.0, -0.1, 0.1}, {0.4, 0.1, 0.1}, {0, 0.5, 0}};
  validate_scene(s);
  return scene_to_json(s);
}

}  // namespace

TEST_CASE("scene_io: the schema documents every key of a scene file", "[scene_io][schema]") {
  const Json schema = load_schema();
  CHECK(schema["$schema"] == "https://json-schema.org/draft/2020-12/schema");
  CHECK(schema["properties"]["format"]["const"] == kSceneFormat);
  // the frames are spelled out
  CHECK_THAT(schema["description"].get<std::string>(),
             Catch::Contains("origin on the floor at the centre of the front opening") &&
                 Catch::Contains("x right, y down, z forward"));
  std::set<std::string> covered;
  for (uint64_t seed = 0; seed < 4; ++seed) {
    GeneratorConfig c;
    c.occluders = 6;
    c.random_yaw = seed % 2 == 1;
    check_described(schema, scene_to_json(generate_scene(c, seed)), schema, "scene", covered);
  }
  check_described(schema, base_scene(), schema, "scene", covered);
  // a stacked scene: the polygon rests on the cuboid's top face
  Scene stacked = scene_from_json(base_scene(), "base");
  stacked.model.height[2] = 0.05;
  stacked.state.yaw[1] = 0.0;  // the cuboid spans x in [-0.12, -0.08], z in [0.08, 0.12]
  stacked.state.x[2] = -0.115;
  stacked.state.z[2] = 0.085;
  stacked.state.yaw[2] = 0.0;
  stacked.state.support = {-1, -1, 1};
  validate_scene(stacked);
  check_described(schema, scene_to_json(stacked), schema, "scene", covered);
  // and the schema documents nothing that files do not hold
  std::set<std::string> documented;
  documented_keys(schema, schema, "scene", documented);
  CHECK(covered == documented);
}

// the checker itself notices undocumented keys and wrong types
TEST_CASE("scene_io: the schema check rejects undocumented keys", "[scene_io][schema]") {
  const Json schema = load_schema();
  const Json& object_schema = schema["$defs"]["object"];
  CHECK(object_schema["properties"].contains("pose"));
  CHECK_FALSE(object_schema["properties"].contains("velocity"));
  CHECK_FALSE(type_matches(Json("0.1"), "number"));
  CHECK_FALSE(type_matches(Json(0.5), "integer"));
  CHECK(type_matches(Json(3), "number"));
}

// values survive write + read exactly (doubles are printed round-trip)
TEST_CASE("scene_io: awkward doubles round-trip exactly", "[scene_io]") {
  Json j = base_scene();
  j["objects"][1]["pose"] = {-0.1 + std::ldexp(1.0, -45), 0.1 + 1e-17, M_PI / 3};
  j["objects"][2]["footprint"] = {{0, 0}, {0.1 / 3, 0}, {0, std::sqrt(2.0) / 50}};
  j["camera"]["fx"] = 190.0 + 1.0 / 3;
  j["blade_thickness"] = 0.01 + std::ldexp(1.0, -60);
  const Scene s = scene_from_json(j, "src");
  TempDir dir;
  write_scene_file(s, dir.path + "/s.json");
  const Scene r = read_scene_file(dir.path + "/s.json");
  CHECK(r.state == s.state);
  CHECK(r.state.x[1] == -0.1 + std::ldexp(1.0, -45));
  CHECK(r.state.yaw[1] == M_PI / 3);
  CHECK(r.model.footprint[r.model.footprint_offset[2] + 2].z == std::sqrt(2.0) / 50);
  CHECK(r.model.camera.fx == 190.0 + 1.0 / 3);
  CHECK(r.model.blade_thickness == 0.01 + std::ldexp(1.0, -60));
  CHECK(scene_to_json(r) == scene_to_json(s));
  // yaw and pitch are optional and default to 0
  Json k = base_scene();
  k["camera"].erase("yaw_deg");
  k["camera"].erase("pitch_deg");
  CHECK(scene_from_json(k, "src").model.camera.yaw_deg == 0.0);
}

// the push rule at the target: written always, optional on reading (the paper's "carried")
TEST_CASE("scene_io: target_contact round-trips and defaults to carried", "[scene_io]") {
  Json j = base_scene();
  j.erase("target_contact");
  CHECK(scene_from_json(j, "src").model.target_contact == SceneModel::TargetContact::kCarried);
  j["target_contact"] = "stops";
  const Scene s = scene_from_json(j, "src");
  CHECK(s.model.target_contact == SceneModel::TargetContact::kStops);
  CHECK(scene_to_json(s)["target_contact"] == "stops");
  CHECK(scene_from_json(scene_to_json(s), "again").model.target_contact ==
        SceneModel::TargetContact::kStops);
}

// every bad input is a laxray::Error whose message names the field, prefixed by the source
TEST_CASE("scene_io: bad inputs name the field", "[scene_io]") {
  auto fails = [](const Json& j, std::initializer_list<const char*> parts) {
    INFO(j.dump());
    try {
      scene_from_json(j, "src");
      FAIL("accepted a bad scene");
    } catch (const Error& e) {
      const std::string what = e.what();
      CHECK_THAT(what, Catch::Contains("src"));
      for (const char* p : parts) CHECK_THAT(what, Catch::Contains(p));
    }
  };
  fails(Json::array(), {"JSON object"});
  fails(Json("scene"), {"JSON object"});
  Json j = base_scene();
  j["format"] = 1;
  fails(j, {"src.format", "string"});
  j = base_scene();
  j["shelf"].erase("wall_thickness");
  fails(j, {"missing key src.shelf.wall_thickness"});
  j = base_scene();
  j["shelf"] = 0.5;
  fails(j, {"src.shelf", "object"});
  j = base_scene();
  j["shelf"]["height"] = -0.4;
  fails(j, {"shelf.height", "positive"});
  j = base_scene();
  j["blade_thickness"] = "thin";
  fails(j, {"src.blade_thickness", "number"});
  j = base_scene();
  j["target_contact"] = "pushed";
  fails(j, {"src.target_contact", "carried", "stops"});
  j = base_scene();
  j["target_contact"] = 1;
  fails(j, {"src.target_contact", "string"});
  j = base_scene();
  j["camera"]["position"] = {0.0, 0.1};
  fails(j, {"src.camera.position", "3 numbers"});
  j = base_scene();
  j["camera"]["position"][1] = "up";
  fails(j, {"src.camera.position", "number"});
  j = base_scene();
  j["camera"]["width"] = 0;
  fails(j, {"camera.width"});
  j = base_scene();
  j["camera"]["height"] = 100000;
  fails(j, {"camera.height"});
  j = base_scene();
  j["camera"]["fy"] = 0;
  fails(j, {"camera.fy", "positive"});
  j = base_scene();
  j["camera"]["yaw_deg"] = nullptr;
  fails(j, {"src.camera.yaw_deg", "number"});
  j = base_scene();
  j["objects"][1]["kind"] = 1;
  fails(j, {"src.objects[1].kind", "string"});
  j = base_scene();
  j["objects"][1]["footprint"] = {{0, 0}, {0.01, 0}};
  fails(j, {"src.objects[1].footprint", "3 to 64"});
  j = base_scene();
  j["objects"][1]["footprint"] = Json::array();
  for (int k = 0; k < 65; ++k)
    j["objects"][1]["footprint"].push_back(
        {0.02 * std::cos(k * 2 * M_PI / 65), 0.02 * std::sin(k * 2 * M_PI / 65)});
  fails(j, {"src.objects[1].footprint", "3 to 64"});
  j = base_scene();
  j["objects"][1]["footprint"][2] = {0.02};
  fails(j, {"src.objects[1].footprint[2]", "[x, z]"});
  j = base_scene();
  j["objects"][1]["footprint"][2] = {0.02, "z"};
  fails(j, {"src.objects[1].footprint", "number"});
  j = base_scene();
  j["objects"][1]["color"] = {1, 2};
  fails(j, {"src.objects[1].color", "[r, g, b]"});
  j = base_scene();
  j["objects"][1]["color"] = {256, 0, 0};
  fails(j, {"src.objects[1].color", "[0, 255]"});
  j = base_scene();
  j["objects"][1]["color"] = {-1, 0, 0};
  fails(j, {"src.objects[1].color", "[0, 255]"});
  j = base_scene();
  j["objects"][1]["color"] = {0.5, 0, 0};
  fails(j, {"src.objects[1].color", "integers"});
  j = base_scene();
  j["objects"][1]["pose"] = {0.0, 0.1};
  fails(j, {"src.objects[1].pose", "[x, z, yaw]"});
  j = base_scene();
  j["objects"] = Json::array();
  fails(j, {"exactly one", "found 0"});
  j = base_scene();
  for (int k = 0; k < 250; ++k) j["objects"].push_back(j["objects"][1]);
  fails(j, {"src.objects", "250"});
  // a pentagram turns left at every vertex and has positive area, but is not convex
  j = base_scene();
  j["objects"][1]["footprint"] = Json::array();
  for (int k = 0; k < 5; ++k)
    j["objects"][1]["footprint"].push_back(
        {0.02 * std::cos(4 * M_PI * k / 5), 0.02 * std::sin(4 * M_PI * k / 5)});
  fails(j, {"objects[1].footprint", "convex"});
  // a degenerate footprint: three collinear points
  j = base_scene();
  j["objects"][1]["footprint"] = {{0, 0}, {0.01, 0}, {0.02, 0}};
  fails(j, {"objects[1].footprint", "convex"});
  // overlap and outside (validation runs after parsing)
  j = base_scene();
  j["objects"][1]["pose"] = {0.0, 0.4, 0.0};
  fails(j, {"objects[0] and objects[1] overlap"});
  j = base_scene();
  j["objects"][2]["pose"] = {0.24, 0.1, 0.0};
  fails(j, {"objects[2]", "outside"});
  j = base_scene();
  j["objects"][1]["pose"][2] = "spin";
  fails(j, {"src.objects[1].pose", "number"});
}

TEST_CASE("scene_io: files that cannot be read or written", "[scene_io]") {
  TempDir dir;
  CHECK_THROWS_WITH(read_scene_file(dir.path + "/missing.json"),
                    Catch::Contains("missing.json") && Catch::Contains("cannot open"));
  {
    std::ofstream out(dir.path + "/cut.json");
    const std::string text = base_scene().dump(1);
    out << text.substr(0, text.size() / 3);
  }
  CHECK_THROWS_WITH(read_scene_file(dir.path + "/cut.json"),
                    Catch::Contains("cut.json") && Catch::Contains("malformed JSON"));
  const Scene s = scene_from_json(base_scene());
  { std::ofstream(dir.path + "/file") << "x"; }
  CHECK_THROWS_WITH(write_scene_file(s, dir.path + "/file/s.json"), Catch::Contains("file/s.json"));
  // a valid write then read; the default source name is "scene"
  write_scene_file(s, dir.path + "/ok.json");
  CHECK(read_scene_file(dir.path + "/ok.json").state == s.state);
  CHECK_THROWS_WITH(scene_from_json(Json::array()), Catch::StartsWith("scene"));
}
