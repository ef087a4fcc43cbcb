#include <catch2/catch.hpp>

#include "engine/generator.hpp"

TEST_CASE("a default scene generates") {
  laxray::GeneratorConfig c;
  c.occluders = 4;
  const laxray::Scene s = laxray::generate_scene(c, 1);
  CHECK(s.model.object_count() == 5);
}
