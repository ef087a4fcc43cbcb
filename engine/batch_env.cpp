#include "laxray/engine/batch_env.hpp"

#include <omp.h>

#include <algorithm>
#include <exception>
#include <string>

#include "laxray/base/error.hpp"
#include "laxray/engine/env_privileged.hpp"

namespace laxray {

namespace {

// run body(i) for i in [0, n) on `threads` threads; the first exception is rethrown after all
template <class Body>
void parallel_for(int n, int threads, Body body) {
  std::vector<std::string> errors(static_cast<size_t>(n));
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int i = 0; i < n; ++i) {
    try {
      body(i);
    } catch (const std::exception& e) {
      errors[static_cast<size_t>(i)] = e.what();
    }
  }
  for (int i = 0; i < n; ++i)
    if (!errors[static_cast<size_t>(i)].empty())
      throw Error("env " + std::to_string(i) + ": " + errors[static_cast<size_t>(i)]);
}

}  // namespace

BatchEnv::BatchEnv(int n, const EnvConfig& config, int threads) {
  if (n < 1) throw Error("BatchEnv: the number of environments must be >= 1");
  if (threads < 0) throw Error("BatchEnv: threads must be >= 0");
  threads_ = threads > 0 ? threads : omp_get_max_threads();
  for (int i = 0; i < n; ++i) envs_.push_back(std::make_unique<Env>(config));
}

Env& BatchEnv::env(int i) {
  return const_cast<Env&>(static_cast<const BatchEnv*>(this)->env(i));
}

const Env& BatchEnv::env(int i) const {
  if (i < 0 || i >= size())
    throw Error("BatchEnv: env index " + std::to_string(i) + " is out of [0, " +
                std::to_string(size()) + ")");
  return *envs_[static_cast<size_t>(i)];
}

void BatchEnv::reset(const uint64_t* seeds, const int* occluders, const GeneratorConfig& generator,
                     const uint8_t* active) {
  // the scenes first: a failed generation must leave every env as it was
  std::vector<Scene> scenes(envs_.size());
  parallel_for(size(), threads_, [&](int i) {
    if (active && !active[i]) return;
    GeneratorConfig g = generator;
    g.occluders = occluders[i];
    scenes[static_cast<size_t>(i)] = generate_scene(g, seeds[i]);
  });
  parallel_for(size(), threads_, [&](int i) {
    if (!active || active[i]) env(i).reset(scenes[static_cast<size_t>(i)], seeds[i]);
  });
}

void BatchEnv::observe(std::vector<Observation>& out, const uint8_t* active) {
  out.resize(envs_.size());
  parallel_for(size(), threads_, [&](int i) {
    out[static_cast<size_t>(i)] = !active || active[i] ? env(i).observe() : Observation{};
  });
}

void BatchEnv::observe_into(float* depth, uint8_t* labels, uint8_t* target_mask) {
  const Camera& c0 = env_scene(env(0)).model.camera;
  for (int i = 1; i < size(); ++i) {
    const Camera& c = env_scene(env(i)).model.camera;
    if (c.width != c0.width || c.height != c0.height)
      throw Error("BatchEnv: observe_into needs one camera size for every env");
  }
  const size_t n = static_cast<size_t>(c0.width) * static_cast<size_t>(c0.height);
  parallel_for(size(), threads_, [&](int i) {
    const Observation obs = env(i).observe();
    const size_t at = static_cast<size_t>(i) * n;
    if (depth) std::copy(obs.depth.begin(), obs.depth.end(), depth + at);
    if (labels) std::copy(obs.labels.begin(), obs.labels.end(), labels + at);
    if (target_mask) std::copy(obs.target_mask.begin(), obs.target_mask.end(), target_mask + at);
  });
}

namespace {

// One batched step over actions of type A (a push, or either kind): every active action is
// checked before any env moves, then the envs step in parallel and their results fill `out`
template <class A, class Check>
void step_batch(BatchEnv& b, const A* actions, const uint8_t* active, const BatchStepOut& out,
                int threads, Check check) {
  for (int i = 0; i < b.size(); ++i) {
    const Env& e = b.env(i);
    if ((!active || active[i]) && !e.done()) {
      try {
        check(e, actions[i]);
      } catch (const std::exception& ex) {
        throw Error("env " + std::to_string(i) + ": " + ex.what());
      }
    }
  }
  parallel_for(b.size(), threads, [&](int i) {
    Env& e = b.env(i);
    EnvStep s;
    s.visible_fraction = e.visible_fraction();
    s.done = e.done();
    const bool stepped = (!active || active[i]) && !e.done();
    if (stepped) s = e.step(actions[i]);
    if (out.object) out.object[i] = s.object;
    if (out.actual_distance) out.actual_distance[i] = s.actual_distance;
    if (out.carried) out.carried[i] = s.carried;
    if (out.visible_fraction) out.visible_fraction[i] = s.visible_fraction;
    if (out.done) out.done[i] = s.done ? 1 : 0;
    if (out.outcome)
      out.outcome[i] = stepped && s.kind == ActionKind::kPickPlace ? static_cast<int8_t>(s.outcome)
                                                                   : static_cast<int8_t>(-1);
  });
}

}  // namespace

void BatchEnv::step(const PushAction* pushes, const uint8_t* active, const BatchStepOut& out) {
  step_batch(*this, pushes, active, out, threads_,
             [](const Env& e, const PushAction& p) { e.check_push(p); });
}

void BatchEnv::step(const Action* actions, const uint8_t* active, const BatchStepOut& out) {
  step_batch(*this, actions, active, out, threads_,
             [](const Env& e, const Action& a) { e.check_action(a); });
}

}  // namespace laxray
