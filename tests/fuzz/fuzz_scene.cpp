// libFuzzer target: the scene-file loader (read_scene_text = read_scene_file's parser and
// validation) on arbitrary bytes. A bad input must be a laxray::Error, never a crash, a hang,
// undefined behaviour or another exception; an accepted scene must round-trip exactly.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "laxray/base/error.hpp"
#include "laxray/io/scene_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  laxray::Scene scene;
  try {
    scene = laxray::read_scene_text(text, "fuzz.json");
  } catch (const laxray::Error&) {
    return 0;
  }
  // what write_scene_file writes must read back as the same scene
  const std::string written = laxray::scene_to_json(scene).dump(1) + "\n";
  const laxray::Scene again = laxray::read_scene_text(written, "rewritten.json");
  if (!(again.state == scene.state) ||
      laxray::scene_to_json(again) != laxray::scene_to_json(scene)) {
    std::fprintf(stderr, "scene does not round-trip:\n%s\n", written.c_str());
    std::abort();
  }
  return 0;
}
