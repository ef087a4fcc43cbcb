// Learned perception benchmarks (Google Benchmark, one thread): FcnPerception::predict on
// rendered observations (input reduction, OpenCV DNN forward, expansion and normalisation) and
// the network forward alone, with the committed model (models/fcn.onnx), next to the exact
// oracle on the same observations (LAXRAY_FCN_MODEL=path runs another model). Goal: <= 10 ms per
// observation on one core (met: 5.4-5.6 ms, docs/perception.md). Results: results/bench_fcn.md.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "laxray/engine/generator.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/fcn_model_card.hpp"
#include "laxray/perception/fcn_perception.hpp"
#include "laxray/perception/net_input.hpp"

namespace {

// the committed model, or another one named by LAXRAY_FCN_MODEL (to size a network)
std::string model_path() {
  const char* env = std::getenv("LAXRAY_FCN_MODEL");
  return env ? env : LAXRAY_SOURCE_DIR "/models/fcn.onnx";
}

// eight observations of generated 6-occluder scenes
const std::vector<laxray::Observation>& observations() {
  static const std::vector<laxray::Observation> obs = [] {
    std::vector<laxray::Observation> v;
    laxray::GeneratorConfig g;
    g.occluders = 6;
    for (int k = 0; k < 8; ++k) {
      const laxray::Scene s = laxray::generate_scene(g, 2000 + k);
      laxray::Renderer r(s.model);
      r.set_state(s.state);
      laxray::Frame f;
      r.render(f);
      v.push_back(laxray::make_observation(s.model, f));
    }
    return v;
  }();
  return obs;
}

std::shared_ptr<const laxray::FcnModel> model() {
  static const auto m = laxray::load_fcn_model(model_path());
  return m;
}

void BM_FcnPerception(benchmark::State& state) {
  laxray::FcnPerception fcn(model());
  const auto& obs = observations();
  size_t i = 0;
  (void)fcn.predict(obs[0]);  // builds this thread's network
  for (auto _ : state) benchmark::DoNotOptimize(fcn.predict(obs[i++ % obs.size()]));
}
BENCHMARK(BM_FcnPerception)->Unit(benchmark::kMillisecond);

void BM_FcnForwardOnly(benchmark::State& state) {
  const auto m = model();
  const std::vector<float> input = laxray::net_input(observations()[0], m->width(), m->height());
  (void)m->run(input);
  for (auto _ : state) benchmark::DoNotOptimize(m->run(input));
}
BENCHMARK(BM_FcnForwardOnly)->Unit(benchmark::kMillisecond);

// the forward alone with OpenCV's CPU dispatch off (0, the default: the same outputs on every
// machine) and on (1: the CPU's best kernels), each on a model loaded under that setting
void BM_FcnForwardDispatch(benchmark::State& state) {
  laxray::set_fcn_cpu_dispatch(state.range(0) != 0);
  const auto m = laxray::load_fcn_model(model_path());
  laxray::set_fcn_cpu_dispatch(false);
  const std::vector<float> input = laxray::net_input(observations()[0], m->width(), m->height());
  (void)m->run(input);
  for (auto _ : state) benchmark::DoNotOptimize(m->run(input));
}
BENCHMARK(BM_FcnForwardDispatch)
    ->ArgName("dispatch")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

// the network forward alone on a batch of `range(0)` inputs (the eight observations, repeated):
// per_image_ms is the time per image; max_abs_diff compares every batched output with the same
// input run alone (OpenCV may block a batch's convolutions differently)
void BM_FcnForwardBatch(benchmark::State& state) {
  const auto m = model();
  const int n = static_cast<int>(state.range(0));
  std::vector<float> inputs, singles;
  for (int k = 0; k < n; ++k) {
    const std::vector<float> one = laxray::net_input(
        observations()[static_cast<size_t>(k) % observations().size()], m->width(), m->height());
    inputs.insert(inputs.end(), one.begin(), one.end());
    const std::vector<float> out = m->run(one);
    singles.insert(singles.end(), out.begin(), out.end());
  }
  std::vector<float> out = m->run_batch(inputs, n);
  double diff = 0;
  for (size_t i = 0; i < out.size(); ++i)
    diff = std::max(diff, static_cast<double>(std::abs(out[i] - singles[i])));
  const auto t0 = std::chrono::steady_clock::now();
  for (auto _ : state) benchmark::DoNotOptimize(m->run_batch(inputs, n));
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["per_image_ms"] = 1e3 * seconds / (static_cast<double>(state.iterations()) * n);
  state.counters["max_abs_diff"] = diff;
}
BENCHMARK(BM_FcnForwardBatch)->Arg(1)->Arg(8)->Arg(32)->Unit(benchmark::kMillisecond);

void BM_OraclePerceptionSameObservations(benchmark::State& state) {
  laxray::OraclePerception oracle;
  const auto& obs = observations();
  size_t i = 0;
  (void)oracle.predict(obs[0]);  // builds the silhouette cache once
  for (auto _ : state) benchmark::DoNotOptimize(oracle.predict(obs[i++ % obs.size()]));
}
BENCHMARK(BM_OraclePerceptionSameObservations)->Unit(benchmark::kMillisecond);

}  // namespace
