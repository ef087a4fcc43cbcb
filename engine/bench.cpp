#include "engine/bench.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <tuple>

#include "engine/atomic_file.hpp"
#include "engine/error.hpp"
#include "engine/observe.hpp"
#include "engine/rng.hpp"
#include "engine/rollout.hpp"
#include "policies/fcn_perception.hpp"
#include "policies/perception.hpp"
#include "policies/policy.hpp"

namespace laxray {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

std::vector<int> int_array(const Json& j, const std::string& path) {
  if (!j.is_array()) throw Error(path + " must be an array of integers");
  std::vector<int> out;
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string p = path + "[" + std::to_string(i) + "]";
    if (!j[i].is_number_integer()) throw Error(p + " must be an integer");
    out.push_back(j[i].get<int>());
  }
  return out;
}

void check_keys(const Json& j, const std::set<std::string>& known, const std::string& path,
                const char* what) {
  if (!j.is_object()) throw Error(path + " must be a JSON object");
  for (auto& [key, v] : j.items())
    if (!known.count(key)) throw Error(path + ": unknown " + what + " key \"" + key + "\"");
}

// the DER horizon of a canonical policy name, 0 for the others
int horizon_of(const std::string& p) {
  return p.size() > 3 && p.compare(0, 3, "der") == 0 ? std::atoi(p.c_str() + 3) : 0;
}

// a perception that times its own calls, around the oracle or the FCN
class TimedPerception : public Perception {
 public:
  explicit TimedPerception(Perception& inner) : inner_(inner) {}
  const char* name() const override { return inner_.name(); }
  Occupancy predict(const Observation& obs, PredictMode mode = PredictMode::kObserved) override {
    const auto t0 = Clock::now();
    Occupancy o = inner_.predict(obs, mode);
    seconds += seconds_since(t0);
    return o;
  }
  Occupancy predict_update(const Observation& obs, const Observation& parent,
                           const Occupancy& parent_occ, const PixelRect& changed,
                           PredictMode mode) override {
    const auto t0 = Clock::now();
    Occupancy o = inner_.predict_update(obs, parent, parent_occ, changed, mode);
    seconds += seconds_since(t0);
    return o;
  }
  double seconds = 0;

 private:
  Perception& inner_;
};

struct PolicyTiming {
  long rollouts = 0, decisions = 0;
  double rollout_seconds = 0, decision_seconds = 0, perception_seconds = 0;
};

}  // namespace

void parse_shard(const std::string& text, int& index, int& count) {
  const std::string help =
      "--shard \"" + text + "\": expected i/n with 0 <= i < n (0-based), e.g. 0/4";
  const size_t slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 >= text.size()) throw Error(help);
  const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
  auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 6 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  if (!digits(a) || !digits(b)) throw Error(help);
  index = std::stoi(a);
  count = std::stoi(b);
  if (count < 1 || index >= count) throw Error(help);
}

void apply_bench_config_json(BenchConfig& c, const Json& j, const std::string& src) {
  check_keys(j,
             {"format", "version", "description", "comment", "policies", "occluders", "scenes",
              "seed", "max_actions", "reveal", "horizons", "perception", "fcn_model", "shard",
              "generator", "oracle", "candidates", "der", "noise"},
             src, "bench");
  if (j.contains("noise")) c.noise = noise_model_from_json(j["noise"], src + ".noise");
  if (j.contains("policies")) {
    const Json& p = j["policies"];
    if (p.is_string()) {
      c.policies = split_commas(p.get<std::string>());
    } else if (p.is_array()) {
      c.policies.clear();
      for (size_t i = 0; i < p.size(); ++i) {
        if (!p[i].is_string())
          throw Error(src + ".policies[" + std::to_string(i) + "] must be a string");
        c.policies.push_back(p[i].get<std::string>());
      }
    } else {
      throw Error(src + ".policies must be an array of names or a comma-separated string");
    }
  }
  if (j.contains("occluders")) c.occluders = int_array(j["occluders"], src + ".occluders");
  if (j.contains("horizons")) c.horizons = int_array(j["horizons"], src + ".horizons");
  c.scenes = get_int_or(j, "scenes", src, c.scenes);
  if (j.contains("seed")) {
    const Json& s = j["seed"];
    if (!s.is_number_unsigned() && !(s.is_number_integer() && s.get<int64_t>() >= 0))
      throw Error(src + ".seed must be a non-negative integer");
    c.seed = s.get<uint64_t>();
  }
  c.max_actions = get_int_or(j, "max_actions", src, c.max_actions);
  c.reveal = get_number_or(j, "reveal", src, c.reveal);
  if (j.contains("perception")) c.perception = get_string(j, "perception", src);
  if (j.contains("fcn_model")) c.fcn_model = get_string(j, "fcn_model", src);
  if (j.contains("shard")) {
    const Json& s = j["shard"];
    if (s.is_string()) {
      parse_shard(s.get<std::string>(), c.shard_index, c.shard_count);
    } else {
      check_keys(s, {"index", "count"}, src + ".shard", "shard");
      c.shard_index = get_int(s, "index", src + ".shard");
      c.shard_count = get_int(s, "count", src + ".shard");
    }
  }
  if (j.contains("generator"))
    c.generator = generator_config_from_json(j["generator"], src + ".generator");
  if (j.contains("oracle")) {
    const Json& o = j["oracle"];
    const std::string p = src + ".oracle";
    check_keys(o, {"nx", "nz", "nrot", "depth_tolerance"}, p, "oracle");
    c.pose_grid.nx = get_int_or(o, "nx", p, c.pose_grid.nx);
    c.pose_grid.nz = get_int_or(o, "nz", p, c.pose_grid.nz);
    c.pose_grid.nrot = get_int_or(o, "nrot", p, c.pose_grid.nrot);
    c.occupancy.depth_tolerance =
        get_number_or(o, "depth_tolerance", p, c.occupancy.depth_tolerance);
  }
  if (j.contains("candidates")) {
    const Json& o = j["candidates"];
    const std::string p = src + ".candidates";
    check_keys(o, {"blade_height", "min_push_distance", "blade_margin", "futile_memory"}, p,
               "candidates");
    c.candidates.blade_height = get_number_or(o, "blade_height", p, c.candidates.blade_height);
    c.candidates.min_push_distance =
        get_number_or(o, "min_push_distance", p, c.candidates.min_push_distance);
    c.candidates.blade_margin = get_bool_or(o, "blade_margin", p, c.candidates.blade_margin);
    c.candidates.futile_memory = get_bool_or(o, "futile_memory", p, c.candidates.futile_memory);
  }
  if (j.contains("der")) {
    const Json& o = j["der"];
    const std::string p = src + ".der";
    check_keys(o, {"entropy", "lookahead", "tie_break", "cover_rule", "prediction"}, p, "der");
    if (o.contains("entropy"))
      c.der.entropy = parse_der_entropy(get_string(o, "entropy", p), p + ".entropy");
    if (o.contains("lookahead"))
      c.der.lookahead = parse_der_lookahead(get_string(o, "lookahead", p), p + ".lookahead");
    if (o.contains("tie_break"))
      c.der.tie_break = parse_der_tie_break(get_string(o, "tie_break", p), p + ".tie_break");
    if (o.contains("cover_rule"))
      c.der.cover_rule = parse_der_cover_rule(get_string(o, "cover_rule", p), p + ".cover_rule");
    if (o.contains("prediction")) c.der_prediction = get_string(o, "prediction", p);
  }
}

void finalize_bench_config(BenchConfig& c) {
  for (int h : c.horizons) {
    if (h < 1 || h > 10)
      throw Error("bench: DER horizons must be in [1, 10] (got " + std::to_string(h) + ")");
    const std::string name = "der" + std::to_string(h);
    if (std::find(c.policies.begin(), c.policies.end(), name) == c.policies.end())
      c.policies.push_back(name);
  }
  c.horizons.clear();
  if (c.policies.empty()) throw Error("bench: no policies");
  std::set<std::string> seen;
  OraclePerception probe;  // builds nothing until asked to predict
  for (std::string& p : c.policies) {
    p = canonical_policy_name(p, 1);
    (void)make_policy(p, probe);  // throws naming an unknown policy
    if (!seen.insert(p).second) throw Error("bench: policy " + p + " is listed twice");
  }
  if (c.occluders.empty()) throw Error("bench: no occluder counts");
  std::set<int> occ;
  for (int n : c.occluders) {
    if (n < 0 || n > 200)
      throw Error("bench: occluder counts must be in [0, 200] (got " + std::to_string(n) + ")");
    if (!occ.insert(n).second)
      throw Error("bench: occluder count " + std::to_string(n) + " is listed twice");
  }
  if (c.scenes < 1) throw Error("bench: scenes must be >= 1");
  if (c.max_actions < 0) throw Error("bench: max_actions must be >= 0");
  if (!(c.reveal > 0 && c.reveal <= 1)) throw Error("bench: reveal must be in (0, 1]");
  if (c.perception != "oracle" && c.perception != "fcn")
    throw Error("bench: unknown perception \"" + c.perception + "\" (oracle, fcn)");
  if (c.shard_count < 1 || c.shard_index < 0 || c.shard_index >= c.shard_count)
    throw Error("bench: shard " + std::to_string(c.shard_index) + "/" +
                std::to_string(c.shard_count) + " must satisfy 0 <= i < n");
  if (c.pose_grid.nx < 1 || c.pose_grid.nz < 1 || c.pose_grid.nrot < 1)
    throw Error("bench: oracle nx, nz and nrot must be >= 1");
  if (!(c.occupancy.depth_tolerance >= 0))
    throw Error("bench: oracle depth_tolerance must be >= 0");
  if (c.der_prediction != "image" && c.der_prediction != "simulator")
    throw Error("bench: der.prediction must be \"image\" or \"simulator\" (got \"" +
                c.der_prediction + "\")");
  if (c.der_prediction == "simulator" && c.noise.enabled())
    throw Error("bench: der.prediction \"simulator\" cannot be combined with sensor noise");
}

Json bench_config_to_json(const BenchConfig& c) {
  Json gen = generator_config_to_json(c.generator);
  gen.erase("occluders");  // set per scene from "occluders"
  Json out{{"version", LAXRAY_VERSION},
           {"policies", c.policies},
           {"occluders", c.occluders},
           {"scenes", c.scenes},
           {"seed", c.seed},
           {"max_actions", c.max_actions},
           {"reveal", c.reveal},
           {"perception", c.perception},
           {"shard", {{"index", c.shard_index}, {"count", c.shard_count}}},
           {"generator", gen},
           {"oracle",
            {{"nx", c.pose_grid.nx},
             {"nz", c.pose_grid.nz},
             {"nrot", c.pose_grid.nrot},
             {"depth_tolerance", c.occupancy.depth_tolerance}}},
           {"candidates",
            {{"blade_height", c.candidates.blade_height},
             {"min_push_distance", c.candidates.min_push_distance},
             {"blade_margin", c.candidates.blade_margin},
             {"futile_memory", c.candidates.futile_memory}}},
           {"der",
            {{"entropy", der_entropy_name(c.der.entropy)},
             {"lookahead", der_lookahead_name(c.der.lookahead)},
             {"tie_break", der_tie_break_name(c.der.tie_break)},
             {"cover_rule", der_cover_rule_name(c.der.cover_rule)},
             {"prediction", c.der_prediction}}}};
  if (c.perception == "fcn") out["fcn_model"] = c.fcn_model;
  if (c.noise.enabled()) out["noise"] = noise_model_to_json(c.noise);
  return out;
}

uint64_t bench_scene_seed(uint64_t seed, int occluders, int scene) {
  return stream_key(seed, {static_cast<uint64_t>(occluders), static_cast<uint64_t>(scene)});
}

std::vector<BenchTask> bench_tasks(const BenchConfig& c) {
  // a scene unit (occluders, k) belongs to shard (unit index mod shard count): all policies of
  // a scene run in the same shard, which generates the scene once
  std::vector<BenchTask> units;
  for (size_t o = 0; o < c.occluders.size(); ++o)
    for (int k = 0; k < c.scenes; ++k) {
      const size_t u = o * static_cast<size_t>(c.scenes) + static_cast<size_t>(k);
      if (u % static_cast<size_t>(c.shard_count) != static_cast<size_t>(c.shard_index)) continue;
      units.push_back({0, static_cast<int>(o), k, bench_scene_seed(c.seed, c.occluders[o], k)});
    }
  std::vector<BenchTask> tasks;
  for (size_t p = 0; p < c.policies.size(); ++p)
    for (BenchTask t : units) {
      t.policy = static_cast<int>(p);
      tasks.push_back(t);
    }
  return tasks;
}

Scene generate_bench_scene(const BenchConfig& config, int occluders, uint64_t scene_seed) {
  GeneratorConfig g = config.generator;
  g.occluders = occluders;
  return generate_scene(g, scene_seed);
}

size_t bench_silhouette_cache(std::vector<std::shared_ptr<const SilhouetteCache>>& caches,
                              const Scene& scene, const PoseGrid& grid) {
  Observation probe;
  probe.camera = scene.model.camera;
  probe.shelf = scene.model.shelf;
  probe.target = scene_target_shape(scene.model);
  size_t c = 0;
  while (c < caches.size() && !caches[c]->matches(probe)) ++c;
  if (c == caches.size())
    caches.push_back(
        std::make_shared<const SilhouetteCache>(probe.camera, probe.shelf, probe.target, grid));
  return c;
}

RolloutResult run_bench_rollout(const BenchConfig& cfg, const std::string& policy_name,
                                const Scene& scene, uint64_t scene_seed,
                                const std::shared_ptr<const SilhouetteCache>& cache,
                                const std::shared_ptr<const FcnModel>& fcn_model, bool keep_frames,
                                double* perception_seconds) {
  // each rollout owns its perception and policy
  OraclePerception oracle(cfg.pose_grid, cfg.occupancy, cache);
  std::unique_ptr<FcnPerception> fcn;
  if (fcn_model) fcn = std::make_unique<FcnPerception>(fcn_model);
  TimedPerception perception(fcn ? static_cast<Perception&>(*fcn) : oracle);
  PolicyOptions po;
  po.candidates = cfg.candidates;
  po.der = cfg.der;
  // the `der.prediction = simulator` ablation: DER-n is told the true next observation
  std::unique_ptr<SimulatorPrediction> true_next;
  if (cfg.der_prediction == "simulator") {
    true_next = std::make_unique<SimulatorPrediction>(scene.model);
    po.next_observation = true_next.get();
  }
  std::unique_ptr<Policy> policy = make_policy(policy_name, perception, po);
  RolloutConfig rc;
  rc.true_prediction = true_next.get();
  rc.max_actions = cfg.max_actions;
  rc.reveal = cfg.reveal;
  rc.noise = &cfg.noise;
  rc.noise_key = scene_seed;
  rc.keep_frames = keep_frames;
  RolloutResult r = run_rollout(scene, *policy, rc);
  if (perception_seconds) *perception_seconds = perception.seconds;
  return r;
}

RolloutRecord bench_rollout_record(const std::string& policy, int occluders, int scene,
                                   uint64_t scene_seed, const RolloutResult& r) {
  return RolloutRecord{policy,
                       occluders,
                       scene,
                       scene_seed,
                       r.success,
                       static_cast<int>(r.steps.size()),
                       r.final_visible_fraction,
                       r.termination,
                       trace_hash(r)};
}

BenchResult run_bench(const BenchConfig& config_in, const BenchRunOptions& options) {
  const auto t_start = Clock::now();
  BenchConfig cfg = config_in;
  finalize_bench_config(cfg);
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  const std::vector<BenchTask> tasks = bench_tasks(cfg);
  const std::map<BenchTaskKey, size_t> index = bench_task_index(cfg, tasks);
  std::vector<RolloutRecord> records(tasks.size());
  std::vector<char> done(tasks.size(), 0);

  // rollouts already finished (resume)
  for (const RolloutRecord& r : options.resume) {
    const BenchTaskKey key{r.policy, r.occluders, r.scene};
    auto it = index.find(key);
    if (it == index.end())
      throw Error("resume: " + describe_rollout(key) + " is not part of this configuration");
    if (done[it->second]) throw Error("resume: " + describe_rollout(key) + " appears twice");
    if (r.scene_seed != tasks[it->second].scene_seed)
      throw Error("resume: " + describe_rollout(key) + " has another scene seed");
    records[it->second] = r;
    done[it->second] = 1;
  }
  const long resumed = static_cast<long>(options.resume.size());

  // the scenes that still have rollouts to run, each generated once (in parallel)
  const size_t n_occ = cfg.occluders.size();
  auto unit_of = [&](const BenchTask& t) {
    return static_cast<size_t>(t.occluders_index) * static_cast<size_t>(cfg.scenes) +
           static_cast<size_t>(t.scene);
  };
  std::vector<int> slot(n_occ * static_cast<size_t>(cfg.scenes), -1);
  std::vector<const BenchTask*> unit_tasks;
  for (size_t i = 0; i < tasks.size(); ++i)
    if (!done[i] && slot[unit_of(tasks[i])] < 0) {
      slot[unit_of(tasks[i])] = static_cast<int>(unit_tasks.size());
      unit_tasks.push_back(&tasks[i]);
    }
  std::vector<Scene> scenes(unit_tasks.size());
  std::vector<std::string> scene_errors(unit_tasks.size());
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (long u = 0; u < static_cast<long>(unit_tasks.size()); ++u) {
    const BenchTask& t = *unit_tasks[static_cast<size_t>(u)];
    try {
      scenes[static_cast<size_t>(u)] = generate_bench_scene(
          cfg, cfg.occluders[static_cast<size_t>(t.occluders_index)], t.scene_seed);
    } catch (const std::exception& e) {
      scene_errors[static_cast<size_t>(u)] = e.what();
    }
  }
  for (size_t u = 0; u < unit_tasks.size(); ++u)
    if (!scene_errors[u].empty())
      throw Error(
          "bench: scene " + std::to_string(unit_tasks[u]->scene) + " with " +
          std::to_string(cfg.occluders[static_cast<size_t>(unit_tasks[u]->occluders_index)]) +
          " occluders (seed " + std::to_string(unit_tasks[u]->scene_seed) +
          "): " + scene_errors[u]);
  const double generation_seconds = seconds_since(t_start);

  // the learned perception's model, loaded (and checked) once, shared read-only
  std::shared_ptr<const FcnModel> fcn_model;
  if (cfg.perception == "fcn") fcn_model = std::make_shared<const FcnModel>(cfg.fcn_model);

  // one silhouette cache per distinct camera / shelf / target set-up, shared read-only
  const auto t_cache = Clock::now();
  std::vector<std::shared_ptr<const SilhouetteCache>> caches;
  std::vector<size_t> cache_of(scenes.size());
  for (size_t u = 0; u < scenes.size(); ++u)
    cache_of[u] = bench_silhouette_cache(caches, scenes[u], cfg.pose_grid);
  const double cache_seconds = seconds_since(t_cache);

  // the rollouts still to run, the costliest (longest DER horizon, most occluders) first
  std::vector<size_t> pending;
  for (size_t i = 0; i < tasks.size(); ++i)
    if (!done[i]) pending.push_back(i);
  auto cost = [&](size_t i) {
    return std::make_pair(horizon_of(cfg.policies[tasks[i].policy]),
                          cfg.occluders[static_cast<size_t>(tasks[i].occluders_index)]);
  };
  std::stable_sort(pending.begin(), pending.end(),
                   [&](size_t a, size_t b) { return cost(a) > cost(b); });

  std::mutex mutex;  // guards everything below
  std::vector<PolicyTiming> per_policy(cfg.policies.size());
  long finished = 0;
  std::atomic<bool> abort{false};
  std::string error;
  const auto t_run = Clock::now();
  auto last_progress = t_run, last_checkpoint = t_run;
  // rollouts still to run per scene unit (checkpoint_interval 0: one checkpoint per finished unit)
  std::vector<int> unit_left(slot.size(), 0);
  for (size_t i = 0; i < tasks.size(); ++i)
    if (!done[i]) ++unit_left[unit_of(tasks[i])];
  const long total = static_cast<long>(pending.size());
  auto progress_line = [&](bool final) {
    const double dt = seconds_since(t_run);
    const double rate = dt > 0 ? finished / dt : 0;
    char line[160];
    if (final)
      std::snprintf(line, sizeof line,
                    "bench: %ld/%ld rollouts in %.1f s (%.1f rollouts/s, %d thread(s))", finished,
                    total, dt, rate, threads);
    else
      std::snprintf(line, sizeof line,
                    "bench: %ld/%ld rollouts (%.0f%%), %.1f rollouts/s, ETA %.0f s", finished,
                    total, total > 0 ? 100.0 * finished / total : 100.0, rate,
                    rate > 0 ? (total - finished) / rate : 0.0);
    return std::string(line);
  };
  auto partial = [&] {
    std::vector<RolloutRecord> so_far;
    for (size_t i = 0; i < tasks.size(); ++i)
      if (done[i]) so_far.push_back(records[i]);
    return bench_result_json(
        cfg, so_far, Json{{"threads", threads}, {"checkpoint_seconds", seconds_since(t_start)}},
        false);
  };

#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (long j = 0; j < total; ++j) {
    if (abort.load()) continue;
    const size_t i = pending[static_cast<size_t>(j)];
    const BenchTask& t = tasks[i];
    try {
      const size_t u = static_cast<size_t>(slot[unit_of(t)]);
      double perception_seconds = 0;
      const RolloutResult r =
          run_bench_rollout(cfg, cfg.policies[t.policy], scenes[u], t.scene_seed,
                            caches[cache_of[u]], fcn_model, false, &perception_seconds);
      RolloutRecord rec = bench_rollout_record(
          cfg.policies[t.policy], cfg.occluders[static_cast<size_t>(t.occluders_index)], t.scene,
          t.scene_seed, r);
      double decision = 0;
      for (const StepRecord& s : r.steps) decision += s.decision_seconds;
      std::lock_guard<std::mutex> lock(mutex);
      records[i] = std::move(rec);
      done[i] = 1;
      ++finished;
      PolicyTiming& pt = per_policy[static_cast<size_t>(t.policy)];
      pt.rollouts += 1;
      pt.decisions += static_cast<long>(r.steps.size());  // timed decisions (those that pushed)
      pt.rollout_seconds += r.seconds;
      pt.decision_seconds += decision;
      pt.perception_seconds += perception_seconds;
      if (options.progress && seconds_since(last_progress) >= options.progress_interval) {
        last_progress = Clock::now();
        options.progress(progress_line(false));
      }
      const bool unit_done = --unit_left[unit_of(t)] == 0;
      if (options.checkpoint && (options.checkpoint_interval > 0
                                     ? seconds_since(last_checkpoint) >= options.checkpoint_interval
                                     : unit_done)) {
        last_checkpoint = Clock::now();
        options.checkpoint(partial());
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex);
      if (error.empty())
        error = describe_rollout({cfg.policies[t.policy],
                                  cfg.occluders[static_cast<size_t>(t.occluders_index)], t.scene}) +
                " (scene seed " + std::to_string(t.scene_seed) + "): " + e.what();
      abort = true;
    }
  }
  if (!error.empty()) throw Error("bench: " + error);
  const double run_seconds = seconds_since(t_run);
  if (options.progress) options.progress(progress_line(true));

  BenchResult result;
  result.config = cfg;
  result.rollouts = std::move(records);
  const double wall = seconds_since(t_start);
  Json pp = Json::array();
  double perception_s = 0, policy_s = 0, simulation_s = 0;
  for (size_t p = 0; p < cfg.policies.size(); ++p) {
    const PolicyTiming& t = per_policy[p];
    perception_s += t.perception_seconds;
    policy_s += t.decision_seconds - t.perception_seconds;
    simulation_s += t.rollout_seconds - t.decision_seconds;
    pp.push_back(
        Json{{"policy", cfg.policies[p]},
             {"rollouts", t.rollouts},
             {"decisions", t.decisions},
             {"rollout_seconds_mean", t.rollouts > 0 ? t.rollout_seconds / t.rollouts : 0.0},
             {"decision_seconds_mean", t.decisions > 0 ? t.decision_seconds / t.decisions : 0.0},
             {"rollouts_per_thread_second",
              t.rollout_seconds > 0 ? t.rollouts / t.rollout_seconds : 0.0}});
  }
  result.timing =
      Json{{"threads", threads},
           {"wall_seconds", wall},
           {"scene_generation_seconds", generation_seconds},
           {"silhouette_cache_seconds", cache_seconds},
           {"rollout_phase_seconds", run_seconds},
           {"scenes_generated", scenes.size()},
           {"rollouts_run", finished},
           {"rollouts_resumed", resumed},
           {"rollouts_per_second", wall > 0 ? finished / wall : 0.0},
           {"stage_thread_seconds",
            {{"perception", perception_s}, {"policy", policy_s}, {"simulation", simulation_s}}},
           {"per_policy", pp}};
  return result;
}

void check_output_path(const std::string& path, const std::string& option) {
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  // a FIFO or device (/dev/stdout) is written through: it only has to be writable itself
  if (is_write_through(path) && !fs::is_directory(p, ec)) {
    if (::access(path.c_str(), W_OK) != 0) throw Error(option + " " + path + " is not writable");
    return;
  }
  if (!fs::is_directory(dir, ec))
    throw Error(option + " " + path + ": folder " + dir.string() + " does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw Error(option + " " + path + ": folder " + dir.string() + " is not writable");
  if (fs::is_directory(p, ec)) throw Error(option + " " + path + " is a folder");
}

std::string write_bench_files(const Json& result, const std::string& out,
                              const std::string& markdown) {
  const std::string md = bench_markdown(result);
  if (!out.empty()) write_file_atomic(out, result.dump(2) + "\n");
  if (!markdown.empty()) write_file_atomic(markdown, md);
  return md;
}

}  // namespace laxray
