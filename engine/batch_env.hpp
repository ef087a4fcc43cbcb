#pragma once
// N environments stepped together, in parallel (OpenMP), with the results written into arrays
// the caller owns (EnvPool's shape). Environment i is an Env; every result is the same for any
// thread count, since the environments share nothing.
#include <cstdint>
#include <memory>
#include <vector>

#include "laxray/engine/env.hpp"

namespace laxray {

// the caller's arrays for one batched step, each of length size(); null arrays are skipped
struct BatchStepOut {
  int* object = nullptr;               // (n) simulator object pushed, -1 none
  double* actual_distance = nullptr;   // (n) signed distance moved (m)
  int* carried = nullptr;              // (n) objects that moved
  double* visible_fraction = nullptr;  // (n) of the target, after the step
  uint8_t* done = nullptr;             // (n) 1: revealed or budget spent
  // (n) a pick-and-place's outcome (PickPlaceResult::Outcome), -1 for a push or no step
  int8_t* outcome = nullptr;
};

class BatchEnv {
 public:
  // `threads` 0: the OpenMP default
  BatchEnv(int n, const EnvConfig& config = {}, int threads = 0);
  int size() const { return static_cast<int>(envs_.size()); }
  int threads() const { return threads_; }
  // env i, 0 <= i < size() (laxray::Error otherwise)
  Env& env(int i);
  const Env& env(int i) const;

  // env i reset to generate_scene(generator with occluders[i], seeds[i]); seeds, occluders: (n),
  // with `active` (n) only where active[i] != 0. All or nothing: every scene is generated before
  // any env is reset, so an error (naming the env) leaves every env as it was.
  void reset(const uint64_t* seeds, const int* occluders, const GeneratorConfig& generator = {},
             const uint8_t* active = nullptr);
  // every env's observation, in parallel; `out` is resized to size(); with `active` (n), only
  // those where active[i] != 0 (the others are left empty)
  void observe(std::vector<Observation>& out, const uint8_t* active = nullptr);
  // the observations' images into caller arrays (n x height x width each; all envs must share
  // the camera size); null arrays are skipped
  void observe_into(float* depth, uint8_t* labels, uint8_t* target_mask);
  // push env i with pushes[i] where active[i] != 0 (active null: all), in parallel; inactive or
  // done environments are left as they are (object -1, their current visible fraction). All or
  // nothing: every active push is checked (Env::check_push) before any env is stepped, so an
  // error (naming the env) leaves every env and every output as it was.
  void step(const PushAction* pushes, const uint8_t* active, const BatchStepOut& out);
  // either kind per env (a push or a pick-and-place, by Action's tag), as step(pushes): every
  // active action is checked (Env::check_action) before any env is stepped
  void step(const Action* actions, const uint8_t* active, const BatchStepOut& out);

 private:
  std::vector<std::unique_ptr<Env>> envs_;
  int threads_ = 1;
};

}  // namespace laxray
