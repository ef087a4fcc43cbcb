#include "laxray/bench/bench.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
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
#include "laxray/bench/bench_options.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/io/options_json.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/perception/fcn_perception.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/policies/policy.hpp"

namespace laxray {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// a perception that times its own calls, around the oracle or the FCN. With a reference (the
// exact oracle, when the perception is another), it also scores each real observation's
// distribution against the reference's by the paper's IoU (occupancy_iou); the reference's
// calls are not timed and change nothing the policy sees.
class TimedPerception : public Perception {
 public:
  explicit TimedPerception(Perception& inner, Perception* reference = nullptr)
      : inner_(inner), reference_(reference) {}
  const char* name() const override { return inner_.name(); }
  Occupancy predict(const Observation& obs, PredictMode mode = PredictMode::kObserved) override {
    const auto t0 = Clock::now();
    Occupancy o = inner_.predict(obs, mode);
    seconds += seconds_since(t0);
    score(obs, o, mode);
    return o;
  }
  Occupancy predict_update(const Observation& obs, const Observation& parent,
                           const Occupancy& parent_occ, const PixelRect& changed,
                           PredictMode mode) override {
    const auto t0 = Clock::now();
    Occupancy o = inner_.predict_update(obs, parent, parent_occ, changed, mode);
    seconds += seconds_since(t0);
    score(obs, o, mode);
    return o;
  }
  std::vector<Occupancy> predict_batch(const std::vector<const Observation*>& obs,
                                       PredictMode mode) override {
    const auto t0 = Clock::now();
    std::vector<Occupancy> o = inner_.predict_batch(obs, mode);
    seconds += seconds_since(t0);
    for (size_t i = 0; i < obs.size(); ++i) score(*obs[i], o[i], mode);
    return o;
  }
  bool batches() const override { return inner_.batches(); }
  std::shared_ptr<const SilhouetteCache> silhouettes() const override {
    return inner_.silhouettes();
  }
  // mean IoU against the reference over the real observations scored (-1 when none)
  double iou_mean() const { return scored_ > 0 ? iou_sum_ / scored_ : -1.0; }
  double seconds = 0;

 private:
  void score(const Observation& obs, const Occupancy& o, PredictMode mode) {
    if (!reference_ || mode != PredictMode::kObserved || o.p2d.empty()) return;
    const Occupancy ref = reference_->predict(obs, mode);
    if (ref.p2d.size() != o.p2d.size()) return;
    iou_sum_ += occupancy_iou(o.p2d.data(), ref.p2d.data(), o.p2d.size());
    ++scored_;
  }
  Perception& inner_;
  Perception* reference_;
  double iou_sum_ = 0;
  int scored_ = 0;
};

}  // namespace

BeliefOptions belief_options(const BenchConfig& c) {
  BeliefOptions b = c.policy.belief;
  b.prior = c.generator.objects;
  return b;
}

PolicyOptions bench_policy_options(const BenchConfig& c) {
  PolicyOptions po = c.policy;
  po.belief = belief_options(c);
  return po;
}

uint64_t bench_scene_seed(uint64_t seed, int occluders, int scene) {
  return stream_key(seed, {static_cast<uint64_t>(occluders), static_cast<uint64_t>(scene)});
}

void check_protocol_size(const BenchConfig& c, size_t rollouts, const std::string& source) {
  const double protocol = static_cast<double>(c.policies.size()) *
                          static_cast<double>(c.occluders.size()) * static_cast<double>(c.scenes) /
                          static_cast<double>(c.shard_count);
  if (protocol > 1e6 && protocol > 100.0 * static_cast<double>(rollouts))
    throw Error(source + ": its configuration asks for " + std::to_string(std::llround(protocol)) +
                " rollouts, far more than the " + std::to_string(rollouts) +
                " it holds (is config.scenes right?)");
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
  OptimalOptions o = config.optimal;
  o.candidates = config.policy.candidates;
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
  rc.threshold = cfg.counting.threshold;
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
  Perception& base = fcn ? static_cast<Perception&>(*fcn) : oracle;
  // controlled perception errors (the perception_error section), keyed by the scene's seed
  std::unique_ptr<PerceptionWithErrors> with_errors;
  if (cfg.perception_error.enabled())
    with_errors = std::make_unique<PerceptionWithErrors>(base, cfg.perception_error, scene_seed);
  // the FCN's rollouts score what the policy sees against the exact oracle's P_t
  TimedPerception perception(with_errors ? static_cast<Perception&>(*with_errors) : base,
                             fcn ? &oracle : nullptr);
  PolicyOptions po = bench_policy_options(cfg);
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
  if (fcn)
    r.perception_iou = perception.iou_mean();
  else if (with_errors)
    r.perception_iou = with_errors->iou_mean();
  if (perception_seconds) *perception_seconds = perception.seconds;
  return r;
}

RolloutRecord bench_rollout_record(const std::string& policy, int occluders, int scene,
                                   uint64_t scene_seed, const RolloutResult& r,
                                   const StepCounting& counting) {
  return RolloutRecord{policy,
                       occluders,
                       scene,
                       scene_seed,
                       r.success,
                       counted_steps(r, counting),
                       r.final_visible_fraction,
                       r.termination,
                       trace_hash(r),
                       r.perception_iou};
}

}  // namespace laxray
