#include "laxray/io/config_json.hpp"

#include <set>

#include "laxray/base/error.hpp"
#include "laxray/io/options_json.hpp"
#include "laxray/io/scene_io.hpp"

namespace laxray {

Json generator_config_to_json(const GeneratorConfig& c) {
  Json out = options_to_json(generator_option_table(), c);
  out["shelf"] = shelf_to_json(c.shelf);
  out["camera"] = camera_to_json(c.camera);
  return out;
}

void apply_generator_config_json(GeneratorConfig& c, const Json& j, const std::string& src) {
  if (!j.is_object()) throw Error(src + ": generator config must be a JSON object");
  if (j.contains("shelf")) c.shelf = shelf_from_json(j["shelf"], src + ".shelf");
  if (j.contains("camera")) c.camera = camera_from_json(j["camera"], src + ".camera");
  apply_options_json(generator_option_table(), c, j, src, "generator", {"shelf", "camera"});
}

GeneratorConfig generator_config_from_json(const Json& j, const std::string& src) {
  GeneratorConfig c;
  apply_generator_config_json(c, j, src);
  return c;
}

void apply_noise_model_json(NoiseModel& m, const Json& j, const std::string& src) {
  if (!j.is_object()) throw Error(src + " must be a JSON object");
  if (j.contains("format") && j["format"] != kNoiseFormat)
    throw Error(src + ": unknown format " + j["format"].dump() + " (expected " + kNoiseFormat +
                ")");
  apply_options_json(noise_option_table(), m, j, src, "noise",
                     {"format", "description", "comment"});
}

NoiseModel noise_model_from_json(const Json& j, const std::string& src) {
  NoiseModel m;
  apply_noise_model_json(m, j, src);
  return m;
}

Json noise_model_to_json(const NoiseModel& m) {
  Json out = options_to_json(noise_option_table(), m);
  out["format"] = kNoiseFormat;
  return out;
}

}  // namespace laxray
