#pragma once
// A bench's configuration (the Table I protocol and its options) and the functions that need
// nothing but it; no JSON types, so outside projects can include it (bench/bench_api.hpp runs
// it). The scenario-file keys are applied by apply_bench_config_json (bench/bench.hpp).
#include <cstdint>
#include <string>
#include <vector>

#include "laxray/bench/step_counting.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/noise.hpp"
#include "laxray/perception/occupancy.hpp"
#include "laxray/perception/perception_error.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/policies/policy_optimal.hpp"

namespace laxray {

constexpr const char* kBenchFormat = "laxray.bench/1";

struct BenchConfig {
  std::vector<std::string> policies = {"scan", "gupta", "mdar", "dar", "der1", "der2", "der3"};
  std::vector<int> occluders = {2, 4, 6, 8};
  int scenes = 50;  // per occluder count
  uint64_t seed = 0;
  int max_actions = kDefaultMaxActions;
  double reveal = kDefaultReveal;
  // how the reported steps are counted and when the threshold is tested (step_counting.hpp)
  StepCounting counting;
  std::vector<int> horizons;          // DER sweep: adds der<h>; folded into policies by finalize
  std::string perception = "oracle";  // oracle | fcn
  std::string fcn_model = "models/fcn.onnx";  // with perception fcn (its card beside it)
  GeneratorConfig generator;                  // its `occluders` is set per scene
  PoseGrid pose_grid;
  OccupancyOptions occupancy;
  // the policies' options, one member per section of their registry
  // (policies/option_sections.hpp); belief's prior is the generator's (belief_options, bench.hpp)
  PolicyOptions policy;
  // controlled errors on the perception's P_t (perception/perception_error.hpp; rollout key = the
  // scene's seed); kind none: the perception as it is
  PerceptionErrorOptions perception_error;
  // belief's samples: "observation" (drawn from what the camera sees, the policy's own) or
  // "simulator" (the true layout as the one sample: a privileged ablation,
  // privileged/true_belief.hpp)
  std::string belief_source = "observation";
  // DER-n's next observation: "image" (the paper's prediction from the image) or "simulator"
  // (the true next observation, rendered from the hidden state: an ablation that separates
  // prediction error from the objective; privileged/true_prediction.hpp)
  std::string der_prediction = "image";
  // the `optimal` column's search (privileged/optimal.hpp): its candidates are policy.candidates
  OptimalOptions optimal;
  int shard_index = 0, shard_count = 1;
  NoiseModel noise;  // sensor noise (engine/noise.hpp); rollout key = the scene's seed
};

// Validate and canonicalise: folds horizons into policies ("der" -> "der1"), rejects unknown or
// repeated policies and occluder counts, bad ranges, and perceptions that are not available.
void finalize_bench_config(BenchConfig& config);
// "i/n" with 0 <= i < n; throws a clear error otherwise
void parse_shard(const std::string& text, int& index, int& count);
// the seed of scene `scene` with `occluders` occluders of a bench with base seed `seed`
uint64_t bench_scene_seed(uint64_t seed, int occluders, int scene);

}  // namespace laxray
