#pragma once
// Set-up shared by the generator's test files (test_generator.cpp, test_stacked_generator.cpp):
// a configuration of a given size and family, a scene's file text to compare scenes bit for
// bit, and the target's visible fraction in a scene's first render.
#include <string>

#include "laxray/engine/generator.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/scene_io.hpp"

namespace laxray::test {

// the default generator with `occluders` occluders; the stacked family when `stacked`
inline GeneratorConfig generator_with(int occluders, bool stacked = false) {
  GeneratorConfig c;
  c.occluders = occluders;
  c.stacked = stacked;
  return c;
}

// the scene's file text (compact JSON): equal texts are equal scenes, every double included
inline std::string scene_text(const Scene& s) {
  return scene_to_json(s).dump();
}

// the target's visible fraction as the camera first sees the scene
inline double visible_fraction(const Scene& s) {
  Renderer r(s.model);
  r.set_state(s.state);
  Frame f;
  r.render(f);
  return target_visible_fraction(s.model, s.state, f);
}

}  // namespace laxray::test
