// Scene generation: determinism, validity (no overlaps, wall clearance), occlusion at t = 0,
// impossible requests, scene-file and config round trips.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/io/scene_io.hpp"
#include "tests/file_helpers.hpp"
#include "tests/generator_helpers.hpp"

using namespace laxray;
using laxray::test::scene_text;
using laxray::test::visible_fraction;

namespace {

// every object inside the shelf, at least `side` from the side walls, pairwise `gap` apart
void check_layout(const Scene& s, double side, double gap) {
  CHECK_NOTHROW(validate_scene(s));
  const Box2 in = shelf_interior(s.model.shelf);
  std::vector<std::vector<Vec2>> w;
  for (size_t i = 0; i < s.model.object_count(); ++i) {
    w.push_back(world_footprint(s.model, s.state, i));
    const Box2 b = polygon_bounds({w[i].data(), w[i].size()});
    INFO("object " << i);
    CHECK(b.min_x >= in.min_x + side - 1e-12);
    CHECK(b.max_x <= in.max_x - side + 1e-12);
    CHECK(b.min_z >= in.min_z - 1e-12);
    CHECK(b.max_z <= in.max_z + 1e-12);
  }
  for (size_t i = 0; i < w.size(); ++i)
    for (size_t j = i + 1; j < w.size(); ++j) {
      INFO("objects " << i << ", " << j);
      CHECK(polygons_separation({w[i].data(), w[i].size()}, {w[j].data(), w[j].size()}) >=
            gap + 1e-9 - 1e-15);
    }
}

}  // namespace

// same (config, seed): byte-identical scene files; another seed or count: another scene
TEST_CASE("generator: deterministic in (config, seed)", "[generator]") {
  const GeneratorConfig c = test::generator_with(6);
  const std::string a = scene_text(generate_scene(c, 7));
  CHECK(scene_text(generate_scene(c, 7)) == a);
  CHECK(scene_text(generate_scene(c, 8)) != a);
  CHECK(scene_text(generate_scene(test::generator_with(5), 7)) != a);
  // 16 seeds give 16 different scenes
  std::set<std::string> seen;
  for (uint64_t seed = 0; seed < 16; ++seed) seen.insert(scene_text(generate_scene(c, seed)));
  CHECK(seen.size() == 16);
  // a huge seed works too
  CHECK(scene_text(generate_scene(c, ~0ull)) == scene_text(generate_scene(c, ~0ull)));
}

// generating in two threads at once gives the sequential scenes (one Renderer per scene)
TEST_CASE("generator: threads give the sequential result", "[generator]") {
  const GeneratorConfig c = test::generator_with(4);
  std::vector<std::string> sequential, parallel(8);
  for (uint64_t seed = 0; seed < 8; ++seed)
    sequential.push_back(scene_text(generate_scene(c, seed)));
  auto work = [&](uint64_t first) {
    for (uint64_t seed = first; seed < 8; seed += 2)
      parallel[seed] = scene_text(generate_scene(c, seed));
  };
  std::thread t0(work, 0), t1(work, 1);
  t0.join();
  t1.join();
  CHECK(parallel == sequential);
}

// what is placed: the target first (green, the requested aspect ratio), then the occluders
// from the paper's two families
TEST_CASE("generator: objects follow the configured families", "[generator]") {
  const GeneratorConfig c = test::generator_with(8);
  int cuboids = 0, cylinders = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const Scene s = generate_scene(c, seed);
    const SceneModel& m = s.model;
    REQUIRE(m.object_count() == 9);
    REQUIRE(m.target == 0);
    CHECK(m.kind[0] == ObjectKind::kTarget);
    CHECK(m.height[0] == Approx(0.07));
    const Box2 tb = polygon_bounds(m.local_footprint(0));
    CHECK(tb.max_x - tb.min_x == Approx(0.07));
    CHECK(tb.max_z - tb.min_z == Approx(0.07));
    for (size_t i = 1; i < m.object_count(); ++i) {
      INFO("seed " << seed << " object " << i);
      CHECK(m.color[i] != m.color[0]);
      CHECK(s.state.yaw[i] == 0.0);
      const Box2 b = polygon_bounds(m.local_footprint(i));
      if (m.kind[i] == ObjectKind::kCuboid) {
        ++cuboids;
        CHECK(m.footprint_count[i] == 4);
        CHECK(m.height[i] == c.objects.cuboid_height);
        CHECK(b.max_x - b.min_x >= c.objects.cuboid_side_min - 1e-12);
        CHECK(b.max_x - b.min_x <= c.objects.cuboid_side_max + 1e-12);
        CHECK(b.max_x - b.min_x == Approx(b.max_z - b.min_z));  // square base
      } else {
        REQUIRE(m.kind[i] == ObjectKind::kCylinder);
        ++cylinders;
        CHECK(m.footprint_count[i] == static_cast<uint32_t>(c.objects.cylinder_sides));
        const Vec2 v = m.local_footprint(i).v[0];
        const double r = std::sqrt(v.x * v.x + v.z * v.z);
        CHECK(r >= c.objects.cylinder_radius_min - 1e-12);
        CHECK(r <= c.objects.cylinder_radius_max + 1e-12);
        CHECK(m.height[i] >= c.objects.cylinder_height_min);
        CHECK(m.height[i] <= c.objects.cylinder_height_max);
      }
    }
  }
  // probability 0.5 over 80 draws: both families appear
  CHECK(cuboids > 15);
  CHECK(cylinders > 15);
}

// the five target aspect ratios keep the 0.07 m cube's frontal area
TEST_CASE("generator: target aspect ratios", "[generator]") {
  for (double r : kTargetAspectRatios) {
    GeneratorConfig c = test::generator_with(4);
    c.target_aspect_ratio = r;
    const Scene s = generate_scene(c, 3);
    const Box2 b = polygon_bounds(s.model.local_footprint(0));
    INFO("aspect ratio " << r);
    CHECK(b.max_x - b.min_x == Approx(0.07 / std::sqrt(r)));
    CHECK(s.model.height[0] == Approx(0.07 * std::sqrt(r)));
    CHECK(s.model.height[0] / (b.max_x - b.min_x) == Approx(r));
    CHECK(visible_fraction(s) == 0.0);
  }
}

// no overlaps, blade clearance from the side walls, inside the shelf; also with a minimum gap,
// a thicker blade, random yaw and another shelf
TEST_CASE("generator: no overlaps and wall clearance", "[generator]") {
  for (int n : {2, 4, 6, 8}) {
    for (uint64_t seed = 0; seed < 6; ++seed) {
      INFO("occluders " << n << " seed " << seed);
      GeneratorConfig c = test::generator_with(n);
      check_layout(generate_scene(c, seed), c.blade_thickness, 0.0);
      c.random_yaw = true;
      check_layout(generate_scene(c, seed), c.blade_thickness, 0.0);
    }
  }
  GeneratorConfig c = test::generator_with(5);
  c.min_gap = 0.015;
  c.blade_thickness = 0.03;
  c.shelf.width = 0.7;
  c.shelf.depth = 0.4;
  for (uint64_t seed = 0; seed < 6; ++seed) {
    const Scene s = generate_scene(c, seed);
    CHECK(s.model.blade_thickness == 0.03);
    CHECK(s.model.shelf.width == 0.7);
    check_layout(s, 0.03, 0.015);
  }
}

// the target starts fully hidden (and is in view, so "hidden" is not trivially true)
TEST_CASE("generator: the target is hidden at t = 0", "[generator]") {
  for (int n : {2, 4, 6, 8}) {
    for (uint64_t seed = 0; seed < 8; ++seed) {
      INFO("occluders " << n << " seed " << seed);
      const Scene s = generate_scene(test::generator_with(n), seed);
      CHECK(target_alone_pixels(s.model, s.state) > 50);
      CHECK(visible_fraction(s) == 0.0);
    }
  }
  // a relaxed limit is honoured too
  GeneratorConfig c = test::generator_with(3);
  c.max_visible_fraction = 0.5;
  for (uint64_t seed = 0; seed < 8; ++seed) CHECK(visible_fraction(generate_scene(c, seed)) <= 0.5);
}

// requests that cannot be met fail with laxray::Error, quickly
TEST_CASE("generator: impossible requests are errors", "[generator]") {
  GeneratorConfig c = test::generator_with(150);
  c.objects.cylinder_probability = 0;
  c.objects.cuboid_side_min = c.objects.cuboid_side_max = 0.10;
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(generate_scene(c, 1), Catch::Contains("150") && Catch::Contains("generator"));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(seconds < 10.0);
  // no occluders: a lone target can never be hidden (few attempts: each one renders)
  GeneratorConfig lone_hidden = test::generator_with(0);
  lone_hidden.max_attempts = 20;
  CHECK_THROWS_WITH(generate_scene(lone_hidden, 1), Catch::Contains("20 attempts"));
  // but may be visible if allowed
  GeneratorConfig visible = test::generator_with(0);
  visible.max_visible_fraction = 1.0;
  const Scene lone = generate_scene(visible, 1);
  CHECK(lone.model.object_count() == 1);
  CHECK(visible_fraction(lone) == 1.0);
}

// bad settings are errors naming the setting
TEST_CASE("generator: bad settings are errors", "[generator]") {
  auto fails = [](auto edit, const char* what) {
    GeneratorConfig c;
    edit(c);
    CHECK_THROWS_WITH(generate_scene(c, 1), Catch::Contains(what));
  };
  fails([](GeneratorConfig& c) { c.occluders = -1; }, "occluders");
  fails([](GeneratorConfig& c) { c.occluders = 201; }, "occluders");
  fails([](GeneratorConfig& c) { c.objects.cuboid_side_min = 0.2; }, "cuboid_side");
  fails([](GeneratorConfig& c) { c.objects.cuboid_side_min = 0; }, "cuboid_side");
  fails([](GeneratorConfig& c) { c.objects.cylinder_radius_max = std::nan(""); },
        "cylinder_radius");
  fails([](GeneratorConfig& c) { c.objects.cylinder_height_min = -1; }, "cylinder_height");
  fails([](GeneratorConfig& c) { c.objects.cylinder_sides = 2; }, "cylinder_sides");
  fails([](GeneratorConfig& c) { c.objects.cylinder_sides = 65; }, "cylinder_sides");
  fails([](GeneratorConfig& c) { c.objects.cylinder_probability = 1.5; }, "cylinder_probability");
  fails([](GeneratorConfig& c) { c.view_cone_probability = -0.1; }, "view_cone_probability");
  fails([](GeneratorConfig& c) { c.max_visible_fraction = std::nan(""); }, "max_visible_fraction");
  fails([](GeneratorConfig& c) { c.min_gap = -0.01; }, "min_gap");
  fails([](GeneratorConfig& c) { c.max_attempts = 0; }, "max_attempts");
  fails([](GeneratorConfig& c) { c.target_aspect_ratio = 0; }, "target_aspect_ratio");
}

// write then read: the same state, the same model, the same JSON, bit for bit
TEST_CASE("generator: scene file round trip", "[generator][scene_io]") {
  test::Scratch dir("laxray_gen");
  GeneratorConfig c = test::generator_with(7);
  c.random_yaw = true;  // non-trivial doubles in every footprint
  c.target_aspect_ratio = 3;
  for (uint64_t seed = 0; seed < 4; ++seed) {
    const Scene s = generate_scene(c, seed);
    const std::string path = dir("scene" + std::to_string(seed) + ".json");
    write_scene_file(s, path);
    const Scene r = read_scene_file(path);
    CHECK(r.state == s.state);
    const SceneModel &a = s.model, &b = r.model;
    CHECK(b.kind == a.kind);
    CHECK(b.footprint_offset == a.footprint_offset);
    CHECK(b.footprint_count == a.footprint_count);
    REQUIRE(b.footprint.size() == a.footprint.size());
    for (size_t k = 0; k < a.footprint.size(); ++k) {
      REQUIRE(b.footprint[k].x == a.footprint[k].x);
      REQUIRE(b.footprint[k].z == a.footprint[k].z);
    }
    CHECK(b.height == a.height);
    CHECK(b.color == a.color);
    CHECK(b.target == a.target);
    CHECK(b.blade_thickness == a.blade_thickness);
    CHECK(shelf_to_json(b.shelf) == shelf_to_json(a.shelf));
    CHECK(camera_to_json(b.camera) == camera_to_json(a.camera));
    CHECK(scene_text(r) == scene_text(s));
    // the file is exactly what write_scene_file writes for the re-read scene
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    CHECK(text == scene_to_json(r).dump(1) + "\n");
  }
  // atomic writes leave no temporary files behind
  for (const auto& e : std::filesystem::directory_iterator(dir.dir))
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
}

// the generator's settings as JSON: round trip, partial overrides, errors naming the key
TEST_CASE("generator: config JSON", "[generator]") {
  GeneratorConfig c;
  c.occluders = 6;
  c.random_yaw = true;
  c.min_gap = 0.005;
  c.camera.pitch_deg = 12;
  c.shelf.width = 0.6;
  const Json j = generator_config_to_json(c);
  CHECK(generator_config_to_json(generator_config_from_json(j, "cfg")) == j);
  // partial override: the rest stays default
  const GeneratorConfig p = generator_config_from_json(Json{{"occluders", 3}}, "cfg");
  Json expected = generator_config_to_json(GeneratorConfig{});
  expected["occluders"] = 3;
  CHECK(generator_config_to_json(p) == expected);
  CHECK(generator_config_to_json(generator_config_from_json(Json::object(), "cfg")) ==
        generator_config_to_json(GeneratorConfig{}));
  // errors
  CHECK_THROWS_WITH(generator_config_from_json(Json{{"occluder", 3}}, "cfg"),
                    Catch::Contains("occluder"));
  CHECK_THROWS_WITH(generator_config_from_json(Json{{"occluders", "4"}}, "cfg"),
                    Catch::Contains("occluders"));
  CHECK_THROWS_WITH(generator_config_from_json(Json{{"occluders", 2.5}}, "cfg"),
                    Catch::Contains("occluders"));
  CHECK_THROWS_WITH(generator_config_from_json(Json{{"random_yaw", 1}}, "cfg"),
                    Catch::Contains("random_yaw"));
  CHECK_THROWS_WITH(generator_config_from_json(Json{{"blade_thickness", 0}}, "cfg"),
                    Catch::Contains("blade_thickness"));
  CHECK_THROWS_WITH(generator_config_from_json(Json{{"shelf", {{"width", 0.5}}}}, "cfg"),
                    Catch::Contains("cfg.shelf"));
  CHECK_THROWS_AS(generator_config_from_json(Json::array(), "cfg"), Error);
}

// scenarios/generator_default.json is the generator's defaults, written out
TEST_CASE("generator: scenarios/generator_default.json holds the defaults", "[generator]") {
  const Json file =
      read_json_file(std::string(LAXRAY_SOURCE_DIR) + "/scenarios/generator_default.json");
  REQUIRE(file.contains("generator"));
  const GeneratorConfig c = generator_config_from_json(file["generator"], "generator_default.json");
  CHECK(generator_config_to_json(c) == generator_config_to_json(GeneratorConfig{}));
  // every default is spelled out, not left implicit
  CHECK(file["generator"] == generator_config_to_json(GeneratorConfig{}));
}
