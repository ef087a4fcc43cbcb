#pragma once
// The simulator's hidden state behind an Env: for the simulator's own tools, the evaluation and
// the privileged ablations (the optimum, DER-n told the true next observation, belief told the
// true layout), never for a policy, which sees Env::observe() alone. Kept out of env.hpp so that
// an env loop that includes only env.hpp cannot reach it by accident.
#include "laxray/engine/env.hpp"

namespace laxray {

// the scene of the last reset (its model and its initial state)
inline const Scene& env_scene(const Env& env) {
  return env.scene_;
}
// the objects' poses now
inline const SceneState& env_state(const Env& env) {
  return env.state_;
}

}  // namespace laxray
