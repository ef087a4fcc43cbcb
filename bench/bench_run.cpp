// run_bench: the Table I runner, in phases over one shared run state (resume, scene
// generation, silhouette caches, the parallel rollouts, timing).
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/bench/machine_context.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/fcn_model_card.hpp"
#include "laxray/perception/fcn_perception.hpp"

namespace laxray {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// the DER horizon of a canonical policy name (the optimum's search counts as 4), 0 for the others
int horizon_of(const std::string& p) {
  if (p == kOptimalName) return 4;
  return p.size() > 3 && p.compare(0, 3, "der") == 0 ? std::atoi(p.c_str() + 3) : 0;
}

struct PolicyTiming {
  long rollouts = 0, decisions = 0;
  double rollout_seconds = 0, decision_seconds = 0, perception_seconds = 0;
};

// everything one run_bench call shares between its phases; a scene unit is (occluder count,
// scene index): all the policies' rollouts of one scene
struct BenchRun {
  BenchConfig cfg;
  const BenchRunOptions& options;
  int threads = 1;
  // where the run is made (bench/machine_context.hpp), taken once at its start: every
  // checkpoint and the result carry it, and a bad dispatch setting fails before any rollout
  Json machine;
  Clock::time_point t_start, t_run;
  std::vector<BenchTask> tasks;
  std::vector<RolloutRecord> records;  // (tasks)
  std::vector<char> done;              // (tasks)
  std::vector<int> slot;               // (occluder counts x scenes): index into scenes, -1 none
  std::vector<const BenchTask*> unit_tasks;  // (scenes): the first task of each unit
  std::vector<Scene> scenes;
  std::shared_ptr<const FcnModel> fcn_model;
  std::vector<std::shared_ptr<const SilhouetteCache>> caches;
  std::vector<size_t> cache_of;  // (scenes): index into caches
  std::vector<size_t> pending;   // task indices still to run, costliest first
  std::vector<int> unit_left;    // (occluder counts x scenes): rollouts still to run
  std::vector<PolicyTiming> per_policy;
  long finished = 0, resumed = 0;
  double generation_seconds = 0, cache_seconds = 0, run_seconds = 0;

  BenchRun(const BenchConfig& config, const BenchRunOptions& opts)
      : cfg(config), options(opts), t_start(Clock::now()) {}
  size_t unit_of(const BenchTask& t) const {
    return static_cast<size_t>(t.occluders_index) * static_cast<size_t>(cfg.scenes) +
           static_cast<size_t>(t.scene);
  }
  int occluders_of(const BenchTask& t) const {
    return cfg.occluders[static_cast<size_t>(t.occluders_index)];
  }
};

// rollouts already finished (resume), checked against the tasks
void apply_resume(BenchRun& b) {
  const std::map<BenchTaskKey, size_t> index = bench_task_index(b.cfg, b.tasks);
  for (const RolloutRecord& r : b.options.resume) {
    const BenchTaskKey key{r.policy, r.occluders, r.scene};
    auto it = index.find(key);
    if (it == index.end())
      throw Error("resume: " + describe_rollout(key) + " is not part of this configuration");
    if (b.done[it->second]) throw Error("resume: " + describe_rollout(key) + " appears twice");
    if (r.scene_seed != b.tasks[it->second].scene_seed)
      throw Error("resume: " + describe_rollout(key) + " has another scene seed");
    b.records[it->second] = r;
    b.done[it->second] = 1;
  }
  b.resumed = static_cast<long>(b.options.resume.size());
}

// the scenes that still have rollouts to run, each generated once (in parallel)
void generate_scenes(BenchRun& b) {
  b.slot.assign(b.cfg.occluders.size() * static_cast<size_t>(b.cfg.scenes), -1);
  for (size_t i = 0; i < b.tasks.size(); ++i)
    if (!b.done[i] && b.slot[b.unit_of(b.tasks[i])] < 0) {
      b.slot[b.unit_of(b.tasks[i])] = static_cast<int>(b.unit_tasks.size());
      b.unit_tasks.push_back(&b.tasks[i]);
    }
  b.scenes.resize(b.unit_tasks.size());
  std::vector<std::string> errors(b.unit_tasks.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(b.threads)
  for (long u = 0; u < static_cast<long>(b.unit_tasks.size()); ++u) {
    const BenchTask& t = *b.unit_tasks[static_cast<size_t>(u)];
    try {
      b.scenes[static_cast<size_t>(u)] =
          generate_bench_scene(b.cfg, b.occluders_of(t), t.scene_seed);
    } catch (const std::exception& e) {
      errors[static_cast<size_t>(u)] = e.what();
    }
  }
  for (size_t u = 0; u < b.unit_tasks.size(); ++u)
    if (!errors[u].empty())
      throw Error("bench: scene " + std::to_string(b.unit_tasks[u]->scene) + " with " +
                  std::to_string(b.occluders_of(*b.unit_tasks[u])) + " occluders (seed " +
                  std::to_string(b.unit_tasks[u]->scene_seed) + "): " + errors[u]);
  b.generation_seconds = seconds_since(b.t_start);
}

// the learned perception's model, loaded (and checked) once, and one silhouette cache per
// distinct camera / shelf / target set-up: all shared read-only
void load_shared(BenchRun& b) {
  if (b.cfg.perception == "fcn") b.fcn_model = load_fcn_model(b.cfg.fcn_model);
  const auto t_cache = Clock::now();
  b.cache_of.resize(b.scenes.size());
  for (size_t u = 0; u < b.scenes.size(); ++u)
    b.cache_of[u] = bench_silhouette_cache(b.caches, b.scenes[u], b.cfg.pose_grid);
  b.cache_seconds = seconds_since(t_cache);
}

// the rollouts still to run, the costliest (longest DER horizon, most occluders) first
void order_pending(BenchRun& b) {
  for (size_t i = 0; i < b.tasks.size(); ++i)
    if (!b.done[i]) b.pending.push_back(i);
  auto cost = [&](size_t i) {
    return std::make_pair(horizon_of(b.cfg.policies[b.tasks[i].policy]),
                          b.occluders_of(b.tasks[i]));
  };
  std::stable_sort(b.pending.begin(), b.pending.end(),
                   [&](size_t x, size_t y) { return cost(x) > cost(y); });
  // rollouts still to run per scene unit (checkpoint_interval 0: one checkpoint per unit)
  b.unit_left.assign(b.slot.size(), 0);
  for (size_t i = 0; i < b.tasks.size(); ++i)
    if (!b.done[i]) ++b.unit_left[b.unit_of(b.tasks[i])];
}

std::string progress_line(const BenchRun& b, bool final) {
  const long total = static_cast<long>(b.pending.size());
  const double dt = seconds_since(b.t_run);
  const double rate = dt > 0 ? b.finished / dt : 0;
  char line[160];
  if (final)
    std::snprintf(line, sizeof line,
                  "bench: %ld/%ld rollouts in %.1f s (%.1f rollouts/s, %d thread(s))", b.finished,
                  total, dt, rate, b.threads);
  else
    std::snprintf(line, sizeof line,
                  "bench: %ld/%ld rollouts (%.0f%%), %.1f rollouts/s, ETA %.0f s", b.finished,
                  total, total > 0 ? 100.0 * b.finished / total : 100.0, rate,
                  rate > 0 ? (total - b.finished) / rate : 0.0);
  return std::string(line);
}

// the result so far (complete = false), for checkpoints
Json partial_result(const BenchRun& b) {
  std::vector<RolloutRecord> so_far;
  for (size_t i = 0; i < b.tasks.size(); ++i)
    if (b.done[i]) so_far.push_back(b.records[i]);
  return bench_result_json(b.cfg, so_far,
                           Json{{"threads", b.threads},
                                {"machine", b.machine},
                                {"checkpoint_seconds", seconds_since(b.t_start)}},
                           false);
}

// keep a finished rollout, its timing, then progress and checkpoint (caller holds the lock)
void record_rollout(BenchRun& b, size_t i, RolloutRecord rec, const RolloutResult& r,
                    double perception_seconds, Clock::time_point& last_progress,
                    Clock::time_point& last_checkpoint) {
  const BenchTask& t = b.tasks[i];
  double decision = 0;
  for (const StepRecord& s : r.steps) decision += s.decision_seconds;
  b.records[i] = std::move(rec);
  b.done[i] = 1;
  ++b.finished;
  PolicyTiming& pt = b.per_policy[static_cast<size_t>(t.policy)];
  pt.rollouts += 1;
  pt.decisions += static_cast<long>(r.steps.size());  // timed decisions (those that pushed)
  pt.rollout_seconds += r.seconds;
  pt.decision_seconds += decision;
  pt.perception_seconds += perception_seconds;
  const BenchRunOptions& o = b.options;
  if (o.progress && seconds_since(last_progress) >= o.progress_interval) {
    last_progress = Clock::now();
    o.progress(progress_line(b, false));
  }
  const bool unit_done = --b.unit_left[b.unit_of(t)] == 0;
  if (o.checkpoint &&
      (o.checkpoint_interval > 0 ? seconds_since(last_checkpoint) >= o.checkpoint_interval
                                 : unit_done)) {
    last_checkpoint = Clock::now();
    o.checkpoint(partial_result(b));
  }
}

// the test hook's pause after the first finished rollout (caller holds the lock): timed
// checkpoints go on, a stop ends it
void hold_run(BenchRun& b, Clock::time_point& last_checkpoint) {
  const BenchRunOptions& o = b.options;
  while (o.hold() && !(o.stop && o.stop->load())) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (o.checkpoint && o.checkpoint_interval > 0 &&
        seconds_since(last_checkpoint) >= o.checkpoint_interval) {
      last_checkpoint = Clock::now();
      o.checkpoint(partial_result(b));
    }
  }
}

// stopped from outside before every rollout ran: the finished ones to one last checkpoint, then
// an error (a non-zero exit: the task did not finish)
[[noreturn]] void stop_with_checkpoint(const BenchRun& b, long pending) {
  const bool saved = static_cast<bool>(b.options.checkpoint);
  if (saved) b.options.checkpoint(partial_result(b));
  throw Error("bench: stopped (SIGTERM) with " + std::to_string(b.finished) + " of " +
              std::to_string(pending) + " rollouts of this run finished; " +
              (saved ? "they are in the -o file: rerun with --resume to keep them"
                     : "no -o file, so nothing was kept"));
}

// the pending rollouts in parallel; the first failure stops the rest and is thrown, naming it
void run_rollouts(BenchRun& b) {
  std::mutex mutex;  // guards the run state's results
  std::atomic<bool> abort{false};
  std::string error;
  b.per_policy.assign(b.cfg.policies.size(), PolicyTiming{});
  b.t_run = Clock::now();
  auto last_progress = b.t_run, last_checkpoint = b.t_run;
  bool held = false;  // the test hook's pause has happened (guarded by the mutex)
  const long total = static_cast<long>(b.pending.size());
  const std::atomic<bool>* stop = b.options.stop;
#pragma omp parallel for schedule(dynamic, 1) num_threads(b.threads)
  for (long j = 0; j < total; ++j) {
    if (abort.load() || (stop && stop->load())) continue;
    const size_t i = b.pending[static_cast<size_t>(j)];
    const BenchTask& t = b.tasks[i];
    const std::string& policy = b.cfg.policies[t.policy];
    try {
      const size_t u = static_cast<size_t>(b.slot[b.unit_of(t)]);
      double perception_seconds = 0;
      const RolloutResult r =
          run_bench_rollout(b.cfg, policy, b.scenes[u], t.scene_seed, b.caches[b.cache_of[u]],
                            b.fcn_model, false, &perception_seconds);
      RolloutRecord rec =
          bench_rollout_record(policy, b.occluders_of(t), t.scene, t.scene_seed, r, b.cfg.counting);
      if (!b.options.traces_dir.empty()) {
        Json trace = rollout_to_json(r, true);
        trace["occluders"] = b.occluders_of(t);
        trace["scene"] = t.scene;
        trace["scene_seed"] = t.scene_seed;
        trace["trace_hash"] = rec.trace_hash;
        write_file_atomic(b.options.traces_dir + "/" + policy + "_" +
                              std::to_string(b.occluders_of(t)) + "_" + std::to_string(t.scene) +
                              ".json",
                          trace.dump() + "\n");
      }
      std::lock_guard<std::mutex> lock(mutex);
      record_rollout(b, i, std::move(rec), r, perception_seconds, last_progress, last_checkpoint);
      if (b.options.hold && !held) {
        held = true;
        hold_run(b, last_checkpoint);
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex);
      if (error.empty())
        error = describe_rollout({policy, b.occluders_of(t), t.scene}) + " (scene seed " +
                std::to_string(t.scene_seed) + "): " + e.what();
      abort = true;
    }
  }
  if (!error.empty()) throw Error("bench: " + error);
  if (stop && stop->load() && b.finished < total) stop_with_checkpoint(b, total);
  b.run_seconds = seconds_since(b.t_run);
  if (b.options.progress) b.options.progress(progress_line(b, true));
}

// the result's "timing": phases, throughput, per-stage and per-policy thread seconds
Json bench_timing(const BenchRun& b) {
  const double wall = seconds_since(b.t_start);
  Json pp = Json::array();
  double perception_s = 0, policy_s = 0, simulation_s = 0;
  for (size_t p = 0; p < b.cfg.policies.size(); ++p) {
    const PolicyTiming& t = b.per_policy[p];
    perception_s += t.perception_seconds;
    policy_s += t.decision_seconds - t.perception_seconds;
    const double sim = t.rollout_seconds - t.decision_seconds;
    simulation_s += sim;
    pp.push_back(
        Json{{"policy", b.cfg.policies[p]},
             {"rollouts", t.rollouts},
             {"decisions", t.decisions},
             {"rollout_seconds_mean", t.rollouts > 0 ? t.rollout_seconds / t.rollouts : 0.0},
             {"decision_seconds_mean", t.decisions > 0 ? t.decision_seconds / t.decisions : 0.0},
             {"rollouts_per_thread_second",
              t.rollout_seconds > 0 ? t.rollouts / t.rollout_seconds : 0.0},
             // the simulator's side alone: pushes per second of the rollouts' thread time
             // outside the policy's decisions (resets, observations, pushes, renders)
             {"env_steps_per_thread_second", sim > 0 ? t.decisions / sim : 0.0},
             {"steps_per_thread_second",
              t.rollout_seconds > 0 ? t.decisions / t.rollout_seconds : 0.0}});
  }
  return Json{{"threads", b.threads},
              {"machine", b.machine},
              {"wall_seconds", wall},
              {"scene_generation_seconds", b.generation_seconds},
              {"silhouette_cache_seconds", b.cache_seconds},
              {"rollout_phase_seconds", b.run_seconds},
              {"scenes_generated", b.scenes.size()},
              {"rollouts_run", b.finished},
              {"rollouts_resumed", b.resumed},
              {"rollouts_per_second", wall > 0 ? b.finished / wall : 0.0},
              {"stage_thread_seconds",
               {{"perception", perception_s}, {"policy", policy_s}, {"simulation", simulation_s}}},
              {"per_policy", pp}};
}

}  // namespace

BenchResult run_bench(const BenchConfig& config, const BenchRunOptions& options) {
  BenchRun b(config, options);
  finalize_bench_config(b.cfg);
  b.threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  b.machine = machine_context(b.threads);
  b.tasks = bench_tasks(b.cfg);
  b.records.resize(b.tasks.size());
  b.done.assign(b.tasks.size(), 0);
  apply_resume(b);
  generate_scenes(b);
  load_shared(b);
  order_pending(b);
  run_rollouts(b);
  BenchResult result;
  result.config = b.cfg;
  result.rollouts = std::move(b.records);
  result.timing = bench_timing(b);
  return result;
}

}  // namespace laxray
