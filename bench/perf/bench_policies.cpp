// Policy decision benchmarks (Google Benchmark, one thread): Policy::decide on the first
// observation of generated scenes, per policy against the occluder count (2, 4, 6, 8), and
// DER-n against n (1, 2, 3) at 6 occluders. One SilhouetteCache is built per set-up outside the
// timed loop and shared by every iteration (OraclePerception takes it as a shared_ptr), so only
// the decision is timed: perception of the observation, candidate pushes, and for DER-n the
// predicted observations and their distributions. Each iteration decides with a fresh memory
// (a first decision), cycling through the scenes. Results: results/bench_policies.md.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "laxray/bench/bench.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/privileged/particle_coverage.hpp"
#include "laxray/privileged/true_belief.hpp"

namespace {

constexpr int kScenes = 4;  // observations cycled through per benchmark

struct PolicyCase {
  std::vector<laxray::Observation> observations;
  std::shared_ptr<const laxray::SilhouetteCache> cache;
};

// kScenes generated scenes (default generator: target fully hidden) per occluder count, their
// first observations and the set-up's silhouette cache, kept for the process
const PolicyCase& policy_case(int occluders) {
  static std::map<int, std::unique_ptr<PolicyCase>> cases;
  auto& c = cases[occluders];
  if (!c) {
    c = std::make_unique<PolicyCase>();
    laxray::GeneratorConfig config;
    config.occluders = occluders;
    for (int k = 0; k < kScenes; ++k) {
      const laxray::Scene s = laxray::generate_scene(config, 2000 + k);
      laxray::Renderer r(s.model);
      r.set_state(s.state);
      laxray::Frame f;
      r.render(f);
      c->observations.push_back(laxray::make_observation(s.model, f));
      if (!c->cache)
        c->cache = std::make_shared<const laxray::SilhouetteCache>(
            s.model.camera, s.model.shelf, laxray::scene_target_shape(s.model), laxray::PoseGrid{});
    }
  }
  return *c;
}

void decide_loop(benchmark::State& state, const std::string& policy, int occluders,
                 laxray::PolicyOptions options = {}) {
  const PolicyCase& c = policy_case(occluders);
  laxray::OraclePerception perception(laxray::PoseGrid{}, laxray::OccupancyOptions{}, c.cache);
  const std::unique_ptr<laxray::Policy> p = laxray::make_policy(policy, perception, options);
  size_t i = 0;
  long candidates = 0;
  for (auto _ : state) {
    p->reset();  // a fresh search each iteration
    const laxray::Decision d = p->decide(c.observations[i++ % c.observations.size()]);
    candidates += d.candidates;
    benchmark::DoNotOptimize(d.action.distance);
  }
  state.counters["candidates"] =
      benchmark::Counter(static_cast<double>(candidates), benchmark::Counter::kAvgIterations);
}

const char* const kPolicyNames[] = {"scan", "gupta", "mdar", "dar", "der1"};

// decision time against the occluder count; arg 0: policy index in kPolicyNames, arg 1: occluders
void BM_PolicyDecide(benchmark::State& state) {
  const std::string name = kPolicyNames[state.range(0)];
  state.SetLabel(name);
  decide_loop(state, name, static_cast<int>(state.range(1)));
}
BENCHMARK(BM_PolicyDecide)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {2, 4, 6, 8}})
    ->ArgNames({"policy", "occluders"})
    ->Unit(benchmark::kMillisecond);

// DER-n against the horizon n at 6 occluders
void BM_PolicyDerHorizon(benchmark::State& state) {
  const std::string name = "der" + std::to_string(state.range(0));
  state.SetLabel(name);
  decide_loop(state, name, 6);
}
BENCHMARK(BM_PolicyDerHorizon)->DenseRange(1, 3)->ArgName("n")->Unit(benchmark::kMillisecond);

// DER-3's decision against the occluder count (arg 0): the paper's tree of 3-push sequences
// (arg 1 = 0) against this project's earlier greedy continuation (arg 1 = 1), both with the
// paper's entropy; tree and greedy alternate, so both meet the same machine load
void BM_Der3Lookahead(benchmark::State& state) {
  laxray::PolicyOptions options;
  options.der.lookahead = state.range(1) == 0 ? laxray::DerOptions::Lookahead::kTree
                                              : laxray::DerOptions::Lookahead::kGreedy;
  state.SetLabel(state.range(1) == 0 ? "tree" : "greedy");
  decide_loop(state, "der3", static_cast<int>(state.range(0)), options);
}
BENCHMARK(BM_Der3Lookahead)
    ->ArgsProduct({{2, 4, 6, 8}, {0, 1}})
    ->ArgNames({"occluders", "greedy"})
    ->Unit(benchmark::kMillisecond);

// Unveil's decision (our policy, policies/unveil.hpp) against DER-3's on the same observations,
// per occluder count (arg 0); arg 1 = 0: unveil, 1: der3 (alternating, under the same load)
void BM_UnveilDecide(benchmark::State& state) {
  const std::string name = state.range(1) == 0 ? "unveil" : "der3";
  state.SetLabel(name);
  decide_loop(state, name, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_UnveilDecide)
    ->ArgsProduct({{2, 4, 6, 8}, {0, 1}})
    ->ArgNames({"occluders", "der3"})
    ->Unit(benchmark::kMillisecond);

// The belief planner's decision (our policy, policies/belief.hpp; default options: 8 samples,
// horizon 2) against unveil's on the same observations, per occluder count (arg 0); arg 1 = 0:
// belief, 1: unveil (alternating). The goal: at most 100 ms at 8 occluders on one thread.
void BM_BeliefDecide(benchmark::State& state) {
  const std::string name = state.range(1) == 0 ? "belief" : "unveil";
  state.SetLabel(name);
  decide_loop(state, name, static_cast<int>(state.range(0)));
}
BENCHMARK(BM_BeliefDecide)
    ->ArgsProduct({{2, 4, 6, 8}, {0, 1}})
    ->ArgNames({"occluders", "unveil"})
    ->Unit(benchmark::kMillisecond);

// Belief's every decision along its own rollouts (the Table I protocol's) on Table I's 50
// scenes at 8 occluders, each timed on the thread's CPU clock (so other jobs on the machine do
// not inflate it): the median and the 99th percentile per decision as counters, for
// `belief.search` horizon (arg 0 = 0), exact (1), and exact with `belief.particles` (2). The
// goals: median <= 100 ms, 99th percentile <= 500 ms. One iteration: every scene once.
class TimedPolicy : public laxray::Policy {
 public:
  explicit TimedPolicy(laxray::Policy& inner) : inner_(inner) {}
  std::string name() const override { return inner_.name(); }
  void reset() override { inner_.reset(); }
  laxray::Decision decide(const laxray::Observation& obs) override {
    const double t0 = thread_seconds();
    laxray::Decision d = inner_.decide(obs);
    seconds.push_back(thread_seconds() - t0);
    return d;
  }
  std::vector<double> seconds;

 private:
  static double thread_seconds() {
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  }
  laxray::Policy& inner_;
};

void BM_BeliefSearchDecisions(benchmark::State& state) {
  constexpr int kOccluders = 8, kRolloutScenes = 50;
  const bool exact = state.range(0) >= 1, particles = state.range(0) == 2;
  state.SetLabel(particles ? "exact+particles" : exact ? "exact" : "horizon");
  static std::vector<laxray::Scene> scenes;
  if (scenes.empty()) {
    laxray::GeneratorConfig config;
    config.occluders = kOccluders;
    for (int k = 0; k < kRolloutScenes; ++k)
      scenes.push_back(laxray::generate_scene(config, laxray::bench_scene_seed(0, kOccluders, k)));
  }
  const PolicyCase& c = policy_case(kOccluders);  // the set-up's silhouette cache
  laxray::PolicyOptions options;
  options.belief.search = exact ? laxray::BeliefSearch::kExact : laxray::BeliefSearch::kHorizon;
  options.belief.particles = particles;
  std::vector<double> all;
  for (auto _ : state)
    for (const laxray::Scene& scene : scenes) {
      laxray::OraclePerception perception(laxray::PoseGrid{}, laxray::OccupancyOptions{}, c.cache);
      const std::unique_ptr<laxray::Policy> p = laxray::make_policy("belief", perception, options);
      TimedPolicy timed(*p);
      const laxray::RolloutResult r = laxray::run_rollout(scene, timed, {});
      benchmark::DoNotOptimize(r.final_visible_fraction);
      all.insert(all.end(), timed.seconds.begin(), timed.seconds.end());
    }
  std::sort(all.begin(), all.end());
  auto at = [&](double q) {
    return all.empty() ? 0.0 : all[std::min(all.size() - 1, static_cast<size_t>(q * all.size()))];
  };
  state.counters["decisions"] = static_cast<double>(all.size());
  state.counters["median_ms"] = 1e3 * at(0.5);
  state.counters["p99_ms"] = 1e3 * at(0.99);
  state.counters["max_ms"] = all.empty() ? 0.0 : 1e3 * all.back();
}
BENCHMARK(BM_BeliefSearchDecisions)
    ->DenseRange(0, 2)
    ->ArgName("exact")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// Belief's particles (`belief.particles`) against today's fresh draws: along belief's rollouts
// with particles on (the Table I protocol's) on Table I's 50 scenes at the occluder count (arg 0),
// at every decision how often the true layout's unseen parts lie inside the spread of the
// samples planned on (privileged/particle_coverage.hpp): the particles (`_c`), and today's draws
// of the same observation (`_f`: a second belief policy with the same memory less the
// particles). Counters per decision index t (t0 .. t3, t4 for t >= 4) and over all (`all`):
// target, backs, hidden (shares covered), their case counts, and `carried` (the mean number of
// particles per decision that are not among today's draws). A diagnostic, not a timing: one
// iteration.
class CoveragePolicy : public laxray::Policy {
 public:
  CoveragePolicy(laxray::Policy& inner, laxray::Perception& perception,
                 const laxray::PolicyOptions& options, laxray::TrueBelief& truth)
      : inner_(inner), perception_(perception), options_(options), truth_(truth) {}
  std::string name() const override { return inner_.name(); }
  void reset() override {
    inner_.reset();
    step_ = 0;
  }
  laxray::Decision decide(const laxray::Observation& obs) override {
    // today's draws: the same memory, no particles to carry
    laxray::PolicyState memory = inner_.save_state();
    memory.erase("belief_particles");
    memory.erase("belief_particle_push");
    const std::unique_ptr<laxray::Policy> fresh =
        laxray::make_policy("belief", perception_, options_);
    fresh->restore_state(memory, "coverage");
    fresh->decide(obs);
    const laxray::Decision d = inner_.decide(obs);
    const std::vector<laxray::BeliefSample> f = particles_of(*fresh), c = particles_of(inner_);
    const laxray::BeliefSample truth = truth_.samples(obs).at(0);
    const size_t t = static_cast<size_t>(std::min(step_++, 4));
    if (counts.size() <= t) counts.resize(t + 1);
    Counts& k = counts[t];
    laxray::add_particle_coverage(truth, c, options_.belief.depth_tolerance, k.carried);
    laxray::add_particle_coverage(truth, f, options_.belief.depth_tolerance, k.fresh);
    ++k.decisions;
    const std::vector<double> fn = laxray::particles_to_numbers(f);
    for (const laxray::BeliefSample& p : c) {
      const std::vector<double> pn = laxray::particles_to_numbers({p});
      bool among = false;
      for (const laxray::BeliefSample& q : f)
        among = among || laxray::particles_to_numbers({q}) == pn;
      k.carried_particles += !among;
    }
    return d;
  }
  struct Counts {
    laxray::ParticleCoverage carried, fresh;
    long decisions = 0, carried_particles = 0;
  };
  std::vector<Counts> counts;  // per decision index (4: 4 and later)

 private:
  static std::vector<laxray::BeliefSample> particles_of(const laxray::Policy& p) {
    const laxray::PolicyState s = p.save_state();
    return s.count("belief_particles")
               ? laxray::particles_from_numbers(s.at("belief_particles"), "coverage")
               : std::vector<laxray::BeliefSample>{};
  }
  laxray::Policy& inner_;
  laxray::Perception& perception_;
  laxray::PolicyOptions options_;
  laxray::TrueBelief& truth_;
  int step_ = 0;
};

void BM_BeliefParticleCoverage(benchmark::State& state) {
  const int occluders = static_cast<int>(state.range(0));
  constexpr int kRolloutScenes = 50;
  laxray::GeneratorConfig config;
  config.occluders = occluders;
  const PolicyCase& c = policy_case(occluders);
  laxray::PolicyOptions options;
  options.belief.particles = true;
  std::vector<CoveragePolicy::Counts> total;
  for (auto _ : state)
    for (int k = 0; k < kRolloutScenes; ++k) {
      const laxray::Scene scene =
          laxray::generate_scene(config, laxray::bench_scene_seed(0, occluders, k));
      laxray::OraclePerception perception(laxray::PoseGrid{}, laxray::OccupancyOptions{}, c.cache);
      const std::unique_ptr<laxray::Policy> p = laxray::make_policy("belief", perception, options);
      laxray::TrueBelief truth(scene.model);
      CoveragePolicy cover(*p, perception, options, truth);
      laxray::RolloutConfig rc;
      rc.true_belief = &truth;  // told the true state before each decision; not a sample source
      const laxray::RolloutResult r = laxray::run_rollout(scene, cover, rc);
      benchmark::DoNotOptimize(r.final_visible_fraction);
      if (total.size() < cover.counts.size()) total.resize(cover.counts.size());
      for (size_t t = 0; t < cover.counts.size(); ++t) {
        CoveragePolicy::Counts& a = total[t];
        const CoveragePolicy::Counts& b = cover.counts[t];
        for (auto [x, y] : {std::pair{&a.carried, &b.carried}, std::pair{&a.fresh, &b.fresh}}) {
          x->target += y->target;
          x->target_cases += y->target_cases;
          x->backs += y->backs;
          x->back_cases += y->back_cases;
          x->hidden += y->hidden;
          x->hidden_cases += y->hidden_cases;
        }
        a.decisions += b.decisions;
        a.carried_particles += b.carried_particles;
      }
    }
  CoveragePolicy::Counts all;
  auto report = [&](const std::string& at, const CoveragePolicy::Counts& k) {
    auto share = [](long n, long d) { return d > 0 ? static_cast<double>(n) / d : 0.0; };
    state.counters[at + "_decisions"] = static_cast<double>(k.decisions);
    state.counters[at + "_carried"] = share(k.carried_particles, k.decisions);
    for (auto [tag, x] : {std::pair{"_c", &k.carried}, std::pair{"_f", &k.fresh}}) {
      state.counters[at + "_target" + tag] = share(x->target, x->target_cases);
      state.counters[at + "_backs" + tag] = share(x->backs, x->back_cases);
      state.counters[at + "_hidden" + tag] = share(x->hidden, x->hidden_cases);
    }
    state.counters[at + "_back_cases"] = static_cast<double>(k.carried.back_cases);
    state.counters[at + "_hidden_cases"] = static_cast<double>(k.carried.hidden_cases);
  };
  for (size_t t = 0; t < total.size(); ++t) {
    report("t" + std::to_string(t), total[t]);
    for (auto [x, y] :
         {std::pair{&all.carried, &total[t].carried}, std::pair{&all.fresh, &total[t].fresh}}) {
      x->target += y->target;
      x->target_cases += y->target_cases;
      x->backs += y->backs;
      x->back_cases += y->back_cases;
      x->hidden += y->hidden;
      x->hidden_cases += y->hidden_cases;
    }
    all.decisions += total[t].decisions;
    all.carried_particles += total[t].carried_particles;
  }
  report("all", all);
}
BENCHMARK(BM_BeliefParticleCoverage)
    ->Arg(4)
    ->Arg(6)
    ->Arg(8)
    ->ArgName("occluders")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

// Whole rollouts (the Table I protocol's: 10 actions, 90 % revealed) of DER-3 against DAR on
// the same scenes (Table I's first eight per count), per occluder count (arg 0); arg 1 = 0:
// DAR, 1: DER-3. The two alternate, so their ratio is measured under the same machine load
// (the goal: a DER-3 rollout costs at most 10x a DAR rollout).
void BM_RolloutDer3VsDar(benchmark::State& state) {
  const int occluders = static_cast<int>(state.range(0));
  const std::string name = state.range(1) == 0 ? "dar" : "der3";
  state.SetLabel(name);
  static std::map<int, std::vector<laxray::Scene>> scenes;
  auto& list = scenes[occluders];
  if (list.empty()) {
    laxray::GeneratorConfig config;
    config.occluders = occluders;
    // Table I's own scenes (scene k of n occluders: bench_scene_seed(0, n, k))
    for (int k = 0; k < 2 * kScenes; ++k)
      list.push_back(laxray::generate_scene(config, laxray::bench_scene_seed(0, occluders, k)));
  }
  const PolicyCase& c = policy_case(occluders);  // the set-up's silhouette cache
  long actions = 0;
  for (auto _ : state) {
    // one iteration: every scene once (so DAR and DER-3 average over the same scenes)
    for (const laxray::Scene& scene : list) {
      laxray::OraclePerception perception(laxray::PoseGrid{}, laxray::OccupancyOptions{}, c.cache);
      const std::unique_ptr<laxray::Policy> p = laxray::make_policy(name, perception);
      const laxray::RolloutResult r = laxray::run_rollout(scene, *p, {});
      actions += static_cast<long>(r.steps.size());
      benchmark::DoNotOptimize(r.final_visible_fraction);
    }
  }
  state.counters["actions"] = benchmark::Counter(static_cast<double>(actions) / list.size(),
                                                 benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_RolloutDer3VsDar)
    ->Args({2, 0})
    ->Args({2, 1})
    ->Args({4, 0})
    ->Args({4, 1})
    ->Args({6, 0})
    ->Args({6, 1})
    ->Args({8, 0})
    ->Args({8, 1})
    ->ArgNames({"occluders", "der3"})
    ->Unit(benchmark::kMillisecond);

}  // namespace
