#pragma once
// The bench (paper §VI-B, Table I): every (policy, occluder count, scene) rollout of a protocol,
// in parallel (OpenMP, dynamic scheduling), on seeded scenes that every policy shares (a paired
// design). Scene k of occluder count n is generate_scene(generator with occluders = n,
// stream_key(seed, {n, k})). Results are stored by task index, so everything but the timing is
// the same for any thread count, any shard split (after merge) and a resumed run.
// Output schema: bench/BENCH_SCHEMA.md.
#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "laxray/bench/bench_config.hpp"
#include "laxray/bench/bench_stats.hpp"
#include "laxray/bench/optimal_rollout.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/io/json_util.hpp"

namespace laxray {

class FcnModel;  // perception/fcn_perception.hpp

// (BenchConfig, bench_scene_seed, parse_shard, finalize_bench_config: bench/bench_config.hpp)

// Apply the keys of a scenario file (or of a result's "config"): policies (array or comma
// string), shard ("i/n" or {index, count}), and the option tables' keys (the top level's
// scenes, occluders, horizons, ...) and sections (bench/bench_options.hpp, docs/options.md;
// generator and noise among them, io/config_json.hpp; noise is written back only when it is not all
// zero); "format", "version", "description" and "comment" are ignored. Unknown keys and bad values
// are errors naming them, prefixed by `source`.
void apply_bench_config_json(BenchConfig& config, const Json& json, const std::string& source);
// one `section.key=value` setting (`key=value` for a top-level key; the value read as JSON, else
// as a string), as from `laxray bench --set`; errors name `source` and the setting
void apply_bench_setting(BenchConfig& config, const std::string& setting,
                         const std::string& source);
// a top-level key's value as a command-line flag gives it (a list as a comma list, "2,4,6";
// `flag`, e.g. "--reveal", names a value of the wrong kind); its range is finalize_bench_config's
// to check ("bench.reveal must be ...")
void apply_bench_flag(BenchConfig& config, const std::string& key, const std::string& text,
                      const std::string& flag);
// everything needed to rerun (with the program version); no horizons (already folded in)
Json bench_config_to_json(const BenchConfig& config);

// the rollouts a configuration asks for (its shard only), in output order: policies, then
// occluder counts (config order), then scene index
struct BenchTask {
  int policy = 0;  // index into config.policies
  int occluders_index = 0;
  int scene = 0;
  uint64_t scene_seed = 0;
};
std::vector<BenchTask> bench_tasks(const BenchConfig& config);
// Throws unless a file holding `rollouts` rollouts could be (part of) its configuration's
// protocol: a configuration asking for over 10^6 rollouts and 100 times those held (a corrupt or
// hand-edited `scenes`) is refused before bench_tasks would allocate them all. `source` names
// the file.
void check_protocol_size(const BenchConfig& config, size_t rollouts, const std::string& source);
// a rollout's key (policy, occluders, scene), the task index of each key, and its description
// for errors: "rollout (dar, 4 occluders, scene 7)"
using BenchTaskKey = std::tuple<std::string, int, int>;
std::map<BenchTaskKey, size_t> bench_task_index(const BenchConfig& config,
                                                const std::vector<BenchTask>& tasks);
std::string describe_rollout(const BenchTaskKey& key);

// One rollout of a protocol exactly as the bench runs it; `laxray report` re-runs rollouts
// through these same functions, so a re-run's trace hash equals the one in the result file.
// scene k of occluder count n: generate_scene(generator with occluders = n, its scene seed)
Scene generate_bench_scene(const BenchConfig& config, int occluders, uint64_t scene_seed);
// the optimum's search options of a protocol (its candidates are the policies')
OptimalOptions optimal_options(const BenchConfig& config);
// the belief planner's options of a run: config.policy.belief with, as the hidden occluders' prior,
// the generator's (one ObjectPrior: the scene's families are belief's prior); the run's reveal
// reaches it through each observation (Observation::reveal)
BeliefOptions belief_options(const BenchConfig& config);
// every policy's options of a run: each PolicyOptions section copied from the config's section
// of the same name (belief through belief_options; the horizon is the policy name's; the
// privileged ablations' models are plugged in by run_bench_rollout)
PolicyOptions bench_policy_options(const BenchConfig& config);
// the index in `caches` of the silhouette cache for the scene's camera / shelf / target set-up,
// built and appended when none matches (not thread-safe: call before the parallel part)
size_t bench_silhouette_cache(std::vector<std::shared_ptr<const SilhouetteCache>>& caches,
                              const Scene& scene, const PoseGrid& grid);
// the rollout of `policy` (canonical name) on `scene`; `fcn_model` with perception fcn (else
// null); `perception_seconds` (optional) receives the time spent in perception
RolloutResult run_bench_rollout(const BenchConfig& config, const std::string& policy,
                                const Scene& scene, uint64_t scene_seed,
                                const std::shared_ptr<const SilhouetteCache>& cache,
                                const std::shared_ptr<const FcnModel>& fcn_model, bool keep_frames,
                                double* perception_seconds = nullptr);
// the result file's record of a rollout, its steps counted by `counting` (step_counting.hpp)
RolloutRecord bench_rollout_record(const std::string& policy, int occluders, int scene,
                                   uint64_t scene_seed, const RolloutResult& result,
                                   const StepCounting& counting = {});

struct BenchRunOptions {
  int threads = 0;                    // 0: the OpenMP default
  std::vector<RolloutRecord> resume;  // finished rollouts to keep (checked against the tasks)
  // progress lines (done/total, rate, ETA), at most every progress_interval seconds; null: quiet
  std::function<void(const std::string&)> progress;
  double progress_interval = 2.0;
  // called with the partial result (complete = false) at most every checkpoint_interval seconds,
  // or, when it is 0, each time a scene unit (all the policies' rollouts of one scene) finishes
  std::function<void(const Json&)> checkpoint;
  double checkpoint_interval = 30.0;
  // non-empty: each rollout run here also writes its trace (with the push diagnostics of
  // bench/rollout.hpp) to traces_dir/POLICY_OCCLUDERS_SCENE.json; the folder must exist
  std::string traces_dir;
  // set from outside (a SIGTERM handler: Slurm pre-empting the task): no rollout starts after
  // it; those running finish, the finished ones go to one last checkpoint, and run_bench throws
  // laxray::Error saying so (a --resume keeps them). Not owned; null: never stopped.
  const std::atomic<bool>* stop = nullptr;
  // a test hook (scripts/test-slurm holds shards at a known point, on a fast or a slow machine):
  // after the first rollout this run finishes, the run pauses while hold() is true, still writing
  // its timed checkpoints and still ended by `stop`; null: never held
  std::function<bool()> hold;
};

struct BenchResult {
  BenchConfig config;
  std::vector<RolloutRecord> rollouts;  // in task order
  Json timing;
};

// Throws laxray::Error naming the rollout (policy, occluders, scene, seed) that failed.
BenchResult run_bench(const BenchConfig& config, const BenchRunOptions& options = {});

}  // namespace laxray
