// The stacked generator family: every scene over many seeds passes validate_scene, holds the
// requested objects with the requested share resting on others (levels, headroom, the stacking
// rule), hides the target at t = 0 from the stacked camera; deterministic per seed; the flat
// generator's scenes unchanged (a stored hash); the crowding measure on a hand-computed scene;
// bad settings and `laxray scene --set`.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/base/hash.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/io/scene_io.hpp"
#include "laxray/tools/dataset.hpp"
#include "tests/file_helpers.hpp"
#include "tests/generator_helpers.hpp"
#include "tests/hand_scenes.hpp"

using namespace laxray;
using laxray::test::scene_text;
using laxray::test::visible_fraction;

namespace {

GeneratorConfig stacked(int occluders) {
  return test::generator_with(occluders, true);
}

// the family's rules on one scene of `c`
void check_stacked_scene(const GeneratorConfig& c, const Scene& s) {
  REQUIRE_NOTHROW(validate_scene(s));
  const size_t n = s.model.object_count();
  CHECK(n == static_cast<size_t>(c.occluders) + 1);
  REQUIRE(s.state.support.size() == n);
  CHECK(s.model.camera == scene_camera(c));
  const size_t t = static_cast<size_t>(s.model.target);
  CHECK(support_of(s.state, t) == -1);
  CHECK(objects_above(s.state, t).empty());
  int on_others = 0;
  std::vector<double> base;
  base_heights(s.model, s.state, base);
  for (size_t i = 0; i < n; ++i) {
    INFO("object " << i);
    if (support_of(s.state, i) >= 0) ++on_others;
    CHECK(stack_level(s.state, i) < c.stack_levels);
    CHECK(base[i] + s.model.height[i] <= s.model.shelf.height - c.stack_headroom + 1e-12);
  }
  CHECK(on_others == stacked_occluders(c));
  CHECK(visible_fraction(s) <= c.max_visible_fraction);
}

}  // namespace

TEST_CASE("stacked generator: scenes over many seeds follow the family's rules",
          "[generator][stacked]") {
  int scenes = 0, two_up = 0;
  for (int occluders = 5; occluders <= 15; ++occluders)
    for (uint64_t seed = 0; seed < 4; ++seed) {
      const GeneratorConfig c = stacked(occluders);
      const Scene s = generate_scene(c, 1000 * seed + occluders);
      INFO("occluders " << occluders << " seed " << seed);
      check_stacked_scene(c, s);
      two_up += floor_crowding(s).max_level >= 2;
      ++scenes;
    }
  CHECK(scenes == 44);
  CHECK(two_up > 0);  // the third level is used
}

TEST_CASE("stacked generator: the share, the levels and the other families",
          "[generator][stacked]") {
  SECTION("share") {
    for (const double share : {0.0, 0.25, 0.6}) {
      GeneratorConfig c = stacked(10);
      c.stacked_share = share;
      INFO("share " << share);
      CHECK(stacked_occluders(c) == static_cast<int>(std::lround(share * 10)));
      for (uint64_t seed = 0; seed < 3; ++seed) check_stacked_scene(c, generate_scene(c, seed));
    }
  }
  SECTION("two levels at most, more headroom, random yaw") {
    GeneratorConfig c = stacked(12);
    c.stack_levels = 2;
    c.stack_headroom = 0.12;
    c.random_yaw = true;
    for (uint64_t seed = 0; seed < 4; ++seed) {
      const Scene s = generate_scene(c, seed);
      check_stacked_scene(c, s);
      CHECK(floor_crowding(s).max_level == 1);
    }
  }
  SECTION("the stacked camera's values replace the base camera's height, distance and pitch") {
    GeneratorConfig c = stacked(6);
    c.camera.position = {0.01, 0.1, -0.45};
    c.camera.fx = 180;
    const Camera cam = scene_camera(c);
    CHECK(cam.position[0] == 0.01);
    CHECK(cam.position[1] == c.stacked_camera_y);
    CHECK(cam.position[2] == c.stacked_camera_z);
    CHECK(cam.pitch_deg == c.stacked_camera_pitch_deg);
    CHECK(cam.fx == 180);
    c.stacked = false;
    CHECK(scene_camera(c) == c.camera);
  }
  SECTION("footprints scaled by stacked_footprint_scale") {
    GeneratorConfig c = stacked(8);
    c.stacked_share = 0;
    c.objects.cylinder_probability = 0;  // cuboids: side U(min, max) x scale
    const Scene s = generate_scene(c, 3);
    for (size_t i = 0; i < s.model.object_count(); ++i) {
      if (s.model.kind[i] == ObjectKind::kTarget) continue;
      const PolygonView fp = s.model.local_footprint(i);
      const Box2 b = polygon_bounds(fp);
      CHECK(b.max_x - b.min_x >= c.objects.cuboid_side_min * c.stacked_footprint_scale - 1e-12);
      CHECK(b.max_x - b.min_x <= c.objects.cuboid_side_max * c.stacked_footprint_scale + 1e-12);
    }
  }
}

// same (config, seed): the same scene, on any thread; another seed: another scene
TEST_CASE("stacked generator: deterministic per seed", "[generator][stacked]") {
  const GeneratorConfig c = stacked(12);
  const std::string a = scene_text(generate_scene(c, 42));
  std::string b;
  std::thread([&] { b = scene_text(generate_scene(c, 42)); }).join();
  CHECK(a == b);
  CHECK(a != scene_text(generate_scene(c, 43)));
  // the scene file keeps the supports
  const Scene s = generate_scene(c, 42);
  CHECK(scene_from_json(scene_to_json(s), "s").state == s.state);
}

// The flat generator is untouched by the family: its scenes (files) for a spread of counts and
// seeds hash to what they were before the family existed (the same value Table I's trace
// hashes and the CI baseline confirm), and no flat scene carries supports.
TEST_CASE("stacked generator: the flat generator's scenes are unchanged", "[generator][stacked]") {
  uint64_t h = kFnv1aOffset;
  for (int occluders : {2, 4, 6, 8})
    for (uint64_t seed = 0; seed < 5; ++seed) {
      const Scene s = generate_scene(test::generator_with(occluders), seed);
      CHECK(s.state.support.empty());
      const std::string text = scene_text(s);
      h = fnv1a(text.data(), text.size(), h);
    }
  CHECK(hex16(h) == "2a1c741ac4285dad");
}

// floor_crowding on a hand-computed scene: the default shelf (usable width 0.50 - 2 x 0.01)
TEST_CASE("stacked generator: the crowding measure", "[generator][stacked]") {
  test::Builder b;
  const int target = b.target(0.0, 0.40);           // x [-0.035, 0.035], z [0.365, 0.435]
  const int low = b.box(-0.20, -0.05, 0.40, 0.10);  // in the target's row
  b.box(0.05, 0.20, 0.10, 0.10);                    // in front: z [0.05, 0.15]
  b.box(-0.24, -0.10, 0.12, 0.04);                  // in front, beside it: z [0.10, 0.14]
  b.on(low, ObjectKind::kCuboid, box_footprint(0.05, 0.05), -0.12, 0.40, 0.05);
  (void)target;
  REQUIRE_NOTHROW(validate_scene(b.scene));
  const FloorCrowding c = floor_crowding(b.scene);
  CHECK(c.stacked == 1);
  CHECK(c.max_level == 1);
  const double usable = 0.48;
  CHECK(c.target_row_room == Approx(usable - 0.07 - 0.15).epsilon(1e-9));
  // in front (z in [0, 0.365]): both boxes cover 0.15 + 0.14 where z in [0.10, 0.14], the first
  // 0.15 elsewhere in [0.05, 0.15], the one in the target's row 0.15 where z in [0.35, 0.365]
  CHECK(c.front_room_min == Approx(usable - 0.29).epsilon(1e-9));
  const double covered = (0.04 * 0.29 + 0.06 * 0.15 + 0.015 * 0.15) / 0.365;
  CHECK(c.front_room_mean == Approx(usable - covered).epsilon(1e-2));
  const double area = 0.07 * 0.07 + 0.15 * 0.10 + 0.15 * 0.10 + 0.14 * 0.04;
  CHECK(c.floor_fill == Approx(area / (0.50 * 0.56)).epsilon(1e-9));
}

TEST_CASE("stacked generator: bad settings are errors", "[generator][stacked]") {
  GeneratorConfig c = stacked(4);
  c.stacked_share = 1.0;  // 4 of 4 on others: nothing on the floor to rest on
  CHECK_THROWS_WITH(generate_scene(c, 1), Catch::Contains("stacked_share"));
  c.stacked_share = 0.5;
  c.stack_levels = 1;
  CHECK_THROWS_WITH(generate_scene(c, 1), Catch::Contains("stack_levels"));
  CHECK_THROWS_WITH(generator_config_from_json(Json{{"stacked_share", 1.5}}, "cfg"),
                    Catch::Contains("stacked_share"));
  CHECK_THROWS_WITH(generator_config_from_json(Json{{"stack_levels", 0}}, "cfg"),
                    Catch::Contains("stack_levels"));
  CHECK_THROWS_WITH(generator_config_from_json(Json{{"stacked", 1}}, "cfg"),
                    Catch::Contains("stacked"));
  CHECK_THROWS_WITH(generator_config_from_json(Json{{"stacked_camera_z", 0.2}}, "cfg"),
                    Catch::Contains("stacked_camera_z"));
}

// `laxray scene --set generator.KEY=VALUE` writes the stacked scene generate_scene makes
TEST_CASE("stacked generator: laxray scene --set", "[generator][stacked][cli]") {
  const test::Scratch scratch("laxray_stackgen");
  const std::string dir = scratch.dir.string(), out = scratch("s.json");
  const test::CliRun r = test::run_laxray(
      dir, "scene -n 10 -s 7 --set generator.stacked=true --set generator.stack_levels=2 -o '" +
               out + "'");
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("4 on others") != std::string::npos);
  GeneratorConfig c = stacked(10);
  c.stack_levels = 2;
  CHECK(read_scene_file(out).state == generate_scene(c, 7).state);
  const test::CliRun bad =
      test::run_laxray(dir, "scene -n 4 -s 1 --set belief.samples=2 -o '" + dir + "/b.json'");
  CHECK(bad.code != 0);
  CHECK(bad.err.find("generator.KEY=VALUE") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir + "/b.json"));
}

// laxray dataset --stacked: both generators stacked, the camera pool around the stacked camera
TEST_CASE("stacked generator: the dataset's stacked family", "[generator][stacked]") {
  DatasetConfig c = default_dataset_config();
  make_dataset_stacked(c);
  CHECK(c.generator.stacked);
  CHECK(c.test_generator.stacked);
  CHECK(c.min_occluders == 5);
  CHECK(c.max_occluders == 15);
  const Camera cam = scene_camera(c.generator);
  CHECK(c.cameras.y_min < cam.position[1]);
  CHECK(c.cameras.y_max > cam.position[1]);
  CHECK(c.cameras.z_min < cam.position[2]);
  CHECK(c.cameras.z_max > cam.position[2]);
  CHECK(c.cameras.pitch_min < cam.pitch_deg);
  CHECK(c.cameras.pitch_max > cam.pitch_deg);
  // the test split keeps its own shapes (taller boxes, pentagons)
  CHECK(c.test_generator.objects.cylinder_sides == 5);
}
