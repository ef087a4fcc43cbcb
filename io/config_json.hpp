#pragma once
// The simulator's configurations as JSON (scenario files): the generator's and the noise
// model's. The simulator itself (engine/) reads no files and knows no JSON.
#include <string>

#include "laxray/engine/generator.hpp"
#include "laxray/engine/noise.hpp"
#include "laxray/io/json_util.hpp"

namespace laxray {

// overrides from a scenario JSON object (unknown keys are an error naming them)
GeneratorConfig generator_config_from_json(const Json& json, const std::string& source);
// the same keys applied over `config` (the keys left out keep its values: --set generator.key)
void apply_generator_config_json(GeneratorConfig& config, const Json& json,
                                 const std::string& source);
Json generator_config_to_json(const GeneratorConfig& config);

// keys as the struct's fields (all optional, default 0 / as above); "format" (laxray.noise/1),
// "description" and "comment" are ignored; unknown keys and out-of-range values are errors
// naming them, prefixed by `source`
NoiseModel noise_model_from_json(const Json& json, const std::string& source);
// the same keys applied over `noise` (--set noise.key)
void apply_noise_model_json(NoiseModel& noise, const Json& json, const std::string& source);
Json noise_model_to_json(const NoiseModel& noise);

}  // namespace laxray
