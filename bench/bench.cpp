#include "laxray/bench/bench.hpp"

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

#include "laxray/base/error.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/perception/fcn_perception.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/policies/policy.hpp"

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
  std::vector<Occupancy> predict_batch(const std::vector<const Observation*>& obs,
                                       PredictMode mode) override {
    const auto t0 = Clock::now();
    std::vector<Occupancy> o = inner_.predict_batch(obs, mode);
    seconds += seconds_since(t0);
    return o;
  }
  bool batches() const override { return inner_.batches(); }
  std::shared_ptr<const SilhouetteCache> silhouettes() const override {
    return inner_.silhouettes();
  }
  double seconds = 0;

 private:
  Perception& inner_;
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

namespace {

// a seed: a non-negative integer (laxray::Error naming `path` otherwise)
uint64_t get_seed(const Json& v, const std::string& path) {
  if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<int64_t>() >= 0))
    throw Error(path + " must be a non-negative integer");
  return v.get<uint64_t>();
}

// the scenario's "oracle", "candidates" and "der" objects
void apply_component_options(BenchConfig& c, const Json& j, const std::string& src) {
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
  if (j.contains("optimal")) {
    const Json& o = j["optimal"];
    const std::string p = src + ".optimal";
    check_keys(o, {"half_steps", "max_states", "beam_width"}, p, "optimal");
    c.optimal_half_steps = get_bool_or(o, "half_steps", p, c.optimal_half_steps);
    c.optimal_beam_width = get_int_or(o, "beam_width", p, c.optimal_beam_width);
    c.optimal_max_states = get_int_or(o, "max_states", p, static_cast<int>(c.optimal_max_states));
  }
  if (j.contains("unveil")) {
    const Json& o = j["unveil"];
    const std::string p = src + ".unveil";
    check_keys(o,
               {"horizon", "visible", "object_weight", "discount", "depth_tolerance", "clip_depths",
                "movable_only", "sweep", "pose_gain"},
               p, "unveil");
    c.unveil.horizon = get_int_or(o, "horizon", p, c.unveil.horizon);
    c.unveil.visible = get_number_or(o, "visible", p, c.unveil.visible);
    c.unveil.object_weight = get_number_or(o, "object_weight", p, c.unveil.object_weight);
    c.unveil.discount = get_number_or(o, "discount", p, c.unveil.discount);
    c.unveil.depth_tolerance = get_number_or(o, "depth_tolerance", p, c.unveil.depth_tolerance);
    c.unveil.clip_depths = get_bool_or(o, "clip_depths", p, c.unveil.clip_depths);
    c.unveil.movable_only = get_bool_or(o, "movable_only", p, c.unveil.movable_only);
    c.unveil.sweep = get_bool_or(o, "sweep", p, c.unveil.sweep);
    c.unveil.pose_gain = get_bool_or(o, "pose_gain", p, c.unveil.pose_gain);
    validate_unveil_options(c.unveil, p);
  }
  if (j.contains("belief")) {
    const Json& o = j["belief"];
    const std::string p = src + ".belief";
    check_keys(o,
               {"samples", "horizon", "hidden_max", "ray_stride", "half_steps", "half_pushes",
                "sampled_pushes", "vote", "seed", "source", "depth_tolerance", "placement_tries"},
               p, "belief");
    BeliefOptions& b = c.belief;
    b.samples = get_int_or(o, "samples", p, b.samples);
    b.horizon = get_int_or(o, "horizon", p, b.horizon);
    b.hidden_max = get_int_or(o, "hidden_max", p, b.hidden_max);
    b.ray_stride = get_int_or(o, "ray_stride", p, b.ray_stride);
    b.half_steps = get_bool_or(o, "half_steps", p, b.half_steps);
    b.half_pushes = get_bool_or(o, "half_pushes", p, b.half_pushes);
    b.vote = get_bool_or(o, "vote", p, b.vote);
    b.sampled_pushes = get_bool_or(o, "sampled_pushes", p, b.sampled_pushes);
    if (o.contains("source")) c.belief_source = get_string(o, "source", p);
    if (o.contains("seed")) b.seed = get_seed(o["seed"], p + ".seed");
    b.depth_tolerance = get_number_or(o, "depth_tolerance", p, b.depth_tolerance);
    b.placement_tries = get_int_or(o, "placement_tries", p, b.placement_tries);
    validate_belief_options(b, p);
  }
}

}  // namespace

void apply_bench_config_json(BenchConfig& c, const Json& j, const std::string& src) {
  check_keys(j, {"format",    "version", "description", "comment", "policies",   "occluders",
                 "scenes",    "seed",    "max_actions", "reveal",  "horizons",   "perception",
                 "fcn_model", "shard",   "generator",   "oracle",  "candidates", "der",
                 "optimal",   "unveil",  "belief",      "noise"},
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
  if (j.contains("seed")) c.seed = get_seed(j["seed"], src + ".seed");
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
  apply_component_options(c, j, src);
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
    // throws naming an unknown policy; the optimum is the harness's own (bench/optimal.hpp)
    if (p != kOptimalName) (void)make_policy(p, probe);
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
  if (c.belief_source != "observation" && c.belief_source != "simulator")
    throw Error("bench: belief.source must be \"observation\" or \"simulator\" (got \"" +
                c.belief_source + "\")");
  if (c.belief_source == "simulator" && c.noise.enabled())
    throw Error("bench: belief.source \"simulator\" cannot be combined with sensor noise");
  if (c.optimal_max_states < 1) throw Error("bench: optimal.max_states must be >= 1");
  if (c.optimal_beam_width < 0) throw Error("bench: optimal.beam_width must be >= 0");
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
             {"prediction", c.der_prediction}}},
           {"unveil",
            {{"horizon", c.unveil.horizon},
             {"visible", c.unveil.visible},
             {"object_weight", c.unveil.object_weight},
             {"discount", c.unveil.discount},
             {"depth_tolerance", c.unveil.depth_tolerance},
             {"clip_depths", c.unveil.clip_depths},
             {"movable_only", c.unveil.movable_only},
             {"sweep", c.unveil.sweep},
             {"pose_gain", c.unveil.pose_gain}}}};
  if (c.perception == "fcn") out["fcn_model"] = c.fcn_model;
  if (c.noise.enabled()) out["noise"] = noise_model_to_json(c.noise);
  // written only when the planner runs, so other results keep their earlier form
  if (std::find(c.policies.begin(), c.policies.end(), "belief") != c.policies.end())
    out["belief"] = {{"samples", c.belief.samples},
                     {"horizon", c.belief.horizon},
                     {"hidden_max", c.belief.hidden_max},
                     {"ray_stride", c.belief.ray_stride},
                     {"half_steps", c.belief.half_steps},
                     {"half_pushes", c.belief.half_pushes},
                     {"vote", c.belief.vote},
                     {"sampled_pushes", c.belief.sampled_pushes},
                     {"source", c.belief_source},
                     {"seed", c.belief.seed},
                     {"depth_tolerance", c.belief.depth_tolerance},
                     {"placement_tries", c.belief.placement_tries}};
  // written only when the optimum runs, so other results keep their earlier form
  if (std::find(c.policies.begin(), c.policies.end(), kOptimalName) != c.policies.end())
    out["optimal"] = {{"half_steps", c.optimal_half_steps},
                      {"max_states", c.optimal_max_states},
                      {"beam_width", c.optimal_beam_width}};
  return out;
}

BeliefOptions belief_options(const BenchConfig& c) {
  BeliefOptions b = c.belief;
  b.reveal = c.reveal;
  const GeneratorConfig& g = c.generator;
  b.cylinder_probability = g.cylinder_probability;
  b.cuboid_side_min = g.cuboid_side_min;
  b.cuboid_side_max = g.cuboid_side_max;
  b.cuboid_height = g.cuboid_height;
  b.cylinder_radius_min = g.cylinder_radius_min;
  b.cylinder_radius_max = g.cylinder_radius_max;
  b.cylinder_height_min = g.cylinder_height_min;
  b.cylinder_height_max = g.cylinder_height_max;
  b.cylinder_sides = g.cylinder_sides;
  return b;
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

std::string describe_rollout(const BenchTaskKey& k) {
  return "rollout (" + std::get<0>(k) + ", " + std::to_string(std::get<1>(k)) +
         " occluders, scene " + std::to_string(std::get<2>(k)) + ")";
}

std::map<BenchTaskKey, size_t> bench_task_index(const BenchConfig& c,
                                                const std::vector<BenchTask>& tasks) {
  std::map<BenchTaskKey, size_t> m;
  for (size_t i = 0; i < tasks.size(); ++i)
    m[{c.policies[tasks[i].policy], c.occluders[tasks[i].occluders_index], tasks[i].scene}] = i;
  return m;
}

OptimalOptions optimal_options(const BenchConfig& config) {
  OptimalOptions o;
  o.candidates = config.candidates;
  o.half_steps = config.optimal_half_steps;
  o.max_states = config.optimal_max_states;
  o.beam_width = config.optimal_beam_width;
  return o;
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
  RolloutConfig rc;
  rc.max_actions = cfg.max_actions;
  rc.reveal = cfg.reveal;
  rc.noise = &cfg.noise;
  rc.noise_key = scene_seed;
  rc.keep_frames = keep_frames;
  if (policy_name == kOptimalName) {
    if (perception_seconds) *perception_seconds = 0;
    return run_optimal_rollout(scene, rc, optimal_options(cfg));
  }
  // each rollout owns its perception and policy
  OraclePerception oracle(cfg.pose_grid, cfg.occupancy, cache);
  std::unique_ptr<FcnPerception> fcn;
  if (fcn_model) fcn = std::make_unique<FcnPerception>(fcn_model);
  TimedPerception perception(fcn ? static_cast<Perception&>(*fcn) : oracle);
  PolicyOptions po;
  po.candidates = cfg.candidates;
  po.der = cfg.der;
  po.unveil = cfg.unveil;
  po.belief = belief_options(cfg);
  // the `der.prediction = simulator` ablation: DER-n is told the true next observation
  std::unique_ptr<SimulatorPrediction> true_next;
  if (cfg.der_prediction == "simulator") {
    true_next = std::make_unique<SimulatorPrediction>(scene.model);
    po.next_observation = true_next.get();
  }
  // the `belief.source = simulator` ablation: belief plans on the true layout
  std::unique_ptr<TrueBelief> true_belief;
  if (cfg.belief_source == "simulator") {
    true_belief = std::make_unique<TrueBelief>(scene.model);
    po.belief_samples = true_belief.get();
  }
  std::unique_ptr<Policy> policy = make_policy(policy_name, perception, po);
  rc.true_prediction = true_next.get();
  rc.true_belief = true_belief.get();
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

}  // namespace laxray
