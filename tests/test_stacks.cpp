// Stacked scenes' model: the support graph's rules (validate_scene), their files, their renders.
#include <catch2/catch.hpp>

#include "hand_scenes.hpp"
#include "laxray/base/error.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/scene_io.hpp"

using namespace laxray;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using laxray::test::Builder;

namespace {

// a 0.20 x 0.10 base box at x = -0.1, a 0.08 cube on it, the target on the floor at the back
Builder two_level() {
  Builder b;
  b.box(-0.20, 0.00, 0.15, 0.10);  // 0: base, top at 0.10
  b.on(0, ObjectKind::kCuboid, box_footprint(0.08, 0.08), -0.10, 0.15, 0.08);  // 1: on it
  b.target(0.12, 0.40);
  return b;
}

std::string error_of(const Scene& scene) {
  try {
    validate_scene(scene);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("stack heights follow the support chain", "[stacks]") {
  Builder b = two_level();
  b.on(1, ObjectKind::kCuboid, box_footprint(0.04, 0.04), -0.10, 0.15, 0.05);  // 3: level 2
  validate_scene(b.scene);
  const SceneState& s = b.scene.state;
  CHECK(is_stacked(s));
  CHECK(base_height(b.scene.model, s, 0) == 0.0);
  CHECK_THAT(base_height(b.scene.model, s, 1), WithinAbs(0.10, 1e-15));
  CHECK_THAT(base_height(b.scene.model, s, 3), WithinAbs(0.18, 1e-15));
  CHECK(stack_level(s, 3) == 2);
  CHECK(objects_above(s, 0) == std::vector<int>{1, 3});
  CHECK(objects_above(s, 2).empty());
  Builder flat;
  flat.box(-0.2, 0.0, 0.15);
  flat.target(0.1, 0.4);
  CHECK_FALSE(is_stacked(flat.scene.state));
  CHECK(flat.scene.state.support.empty());
}

TEST_CASE("validate_scene refuses broken stacks, naming the object", "[stacks]") {
  SECTION("overhanging its support") {
    Builder b = two_level();
    b.scene.state.x[1] = 0.02;  // the cube's right half off the base box
    CHECK_THAT(error_of(b.scene), Contains("objects[1] is unsupported"));
  }
  SECTION("floating: the support index is not an object") {
    Builder b = two_level();
    b.scene.state.support[1] = 7;
    CHECK_THAT(error_of(b.scene), Contains("objects[1].support"));
  }
  SECTION("resting on itself, or a cycle") {
    Builder b = two_level();
    b.scene.state.support[1] = 1;
    CHECK_THAT(error_of(b.scene), Contains("objects[1].support"));
    b.scene.state.support[1] = 0;
    b.scene.state.support[0] = 1;
    CHECK_THAT(error_of(b.scene), Contains("cycle"));
  }
  SECTION("the target off the floor, or carrying something") {
    Builder b = two_level();
    b.scene.state.support[2] = 0;
    CHECK_THAT(error_of(b.scene), Contains("objects[2].support: the target"));
    Builder c = two_level();
    c.scene.state.support[1] = 2;
    c.scene.state.x[1] = 0.12;
    c.scene.state.z[1] = 0.40;
    CHECK_THAT(error_of(c.scene), Contains("nothing rests on the target"));
  }
  SECTION("a stack above the shelf's height") {
    Builder b = two_level();
    b.scene.model.height[1] = 0.35;  // top at 0.45 > 0.40
    CHECK_THAT(error_of(b.scene), Contains("objects[1] reaches above the shelf height"));
  }
  SECTION("overlap only counts where the height ranges overlap") {
    Builder b = two_level();
    // a floor box under the stacked cube's footprint but beside the base: overlaps the base
    b.box(-0.05, 0.05, 0.15, 0.10);
    CHECK_THAT(error_of(b.scene), Contains("objects[0] and objects[3] overlap"));
    // two cubes on one base, side by side, fit; overlapping each other they do not
    Builder c = two_level();
    c.scene.state.x[1] = -0.15;
    c.on(0, ObjectKind::kCuboid, box_footprint(0.08, 0.08), -0.05, 0.15, 0.08);
    CHECK(error_of(c.scene).empty());
    c.scene.state.x[3] = -0.10;
    CHECK_THAT(error_of(c.scene), Contains("objects[1] and objects[3] overlap"));
  }
  SECTION("support list of the wrong length") {
    Builder b = two_level();
    b.scene.state.support.pop_back();
    CHECK_THAT(error_of(b.scene), Contains("one support per object"));
  }
}

TEST_CASE("scene files carry the support, flat files are unchanged", "[stacks][io]") {
  const Builder b = two_level();
  const Json j = scene_to_json(b.scene);
  CHECK(j["objects"][1]["support"] == 0);
  CHECK_FALSE(j["objects"][0].contains("support"));
  const Scene back = scene_from_json(j, "stack.json");
  CHECK(back.state == b.scene.state);
  Builder flat;
  flat.box(-0.2, 0.0, 0.15);
  flat.target(0.1, 0.4);
  const Json f = scene_to_json(flat.scene);
  for (const Json& o : f["objects"]) CHECK_FALSE(o.contains("support"));
  CHECK(scene_from_json(f, "flat.json").state.support.empty());

  Json bad = j;
  bad["objects"][1]["support"] = 5;
  CHECK_THROWS_WITH(scene_from_json(bad, "s.json"),
                    Contains("s.json.objects[1].support must be the index"));
  bad["objects"][1]["support"] = "box";
  CHECK_THROWS_WITH(scene_from_json(bad, "s.json"), Contains("objects[1].support"));
  bad["objects"][1]["support"] = 0;
  bad["objects"][1]["pose"][0] = 0.05;  // off the base's top face
  CHECK_THROWS_WITH(scene_from_json(bad, "s.json"),
                    Contains("s.json: objects[1] is unsupported"));
}

TEST_CASE("a stacked object renders at its level", "[stacks][render]") {
  const Builder b = two_level();
  Renderer r(b.scene.model);
  r.set_state(b.scene.state);
  Frame f;
  r.render(f);
  // the pixels of the upper cube: rows above the base box's top only, at its front face's depth
  const PinholeCamera cam(b.scene.model.camera);
  const uint8_t id = seg_id_of_object(1);
  int pixels = 0;
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const size_t p = static_cast<size_t>(v) * f.width + u;
      if (f.seg[p] != id) continue;
      ++pixels;
      double d[3];
      cam.ray_direction(u, v, d);
      // the ray's height where it reaches the cube's front face (z = 0.11)
      const double t = (0.11 - cam.origin[2]) / d[2];
      const double y = cam.origin[1] + t * d[1];
      CHECK(y >= 0.10 - 1e-3);
      CHECK(y <= 0.18 + 1e-3);
    }
  CHECK(pixels > 100);
  // the same cube on the floor renders where the base box is seen now: moved, not a copy
  Scene flat = b.scene;
  flat.state.support.clear();
  flat.state.x[1] = 0.12;
  flat.state.z[1] = 0.25;
  validate_scene(flat);
  r.set_state(flat.state);
  Frame g;
  r.render(g);
  int low = 0;
  for (int v = 0; v < g.height; ++v)
    for (int u = 0; u < g.width; ++u) low += g.seg[static_cast<size_t>(v) * g.width + u] == id;
  CHECK(low > 100);
}
