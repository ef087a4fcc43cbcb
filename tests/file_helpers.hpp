#pragma once
// Small file helpers shared by the test files that read results back or write bad inputs.
#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>
#include <string>

#include "engine/scene_io.hpp"

namespace laxray::test {

// the whole file as bytes ("" when it cannot be read)
inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

// a small valid scene: the target (object 0) at the back, a 0.04 cuboid (1) at (-0.1, 0.1),
// a 16-gon (2) at (0.1, 0.1)
inline Json three_object_scene() {
  Scene s;
  s.model.add_object(ObjectKind::kTarget, box_footprint(0.07, 0.07), 0.07, {30, 200, 60});
  s.model.add_object(ObjectKind::kCuboid, box_footprint(0.04, 0.04), 0.1, {200, 60, 50});
  s.model.add_object(ObjectKind::kCylinder, regular_polygon_footprint(0.03, 16), 0.15,
                     {60, 90, 200});
  s.state = {{0.0, -0.1, 0.1}, {0.4, 0.1, 0.1}, {0, 0, 0}};
  validate_scene(s);
  return scene_to_json(s);
}

}  // namespace laxray::test
