#pragma once
// Privileged: an Env's whole state, saved and restored, as ALE's cloneState / restoreState and
// MuJoCo's mjData copies let a planner go back. A snapshot holds the hidden state (the scene,
// the true poses, the frame), so it is for planners and tools that may read it, never for a
// policy, which sees Env::observe() alone. The env's noise is counter-based (its streams are
// keyed by the reset's key and the step), so the keys and counters saved here are its whole RNG:
// restored, the same pushes give the same observations and steps bit for bit.
#include <cstdint>
#include <string>
#include <vector>

#include "laxray/engine/env.hpp"
#include "laxray/engine/renderer.hpp"

namespace laxray {

struct EnvSnapshot {
  EnvConfig config;  // the env's configuration, which a restore must match
  bool ready = false;
  Scene scene;
  SceneModel jittered;
  bool noisy = false, jitter = false;
  uint64_t noise_key = 0;
  SceneState state;
  Frame frame;
  std::vector<uint8_t> last_labels;
  std::vector<float>
      last_depth;  // the last observation's depth when noisy (a pick-and-place's test)
  bool observed = false;
  uint64_t episode = 0, resets = 0;
  double visible = 0;
  int target_alone = 0, traced_tiles = 0, steps = 0;
};

// a copy of everything `env` holds between calls
EnvSnapshot save_env_snapshot(const Env& env);
// `env` as it was when `snapshot` was saved (from it or from another env of the same
// configuration); laxray::Error naming the first field that differs, and `env` unchanged,
// when the configurations differ
void restore_env_snapshot(Env& env, const EnvSnapshot& snapshot);
// "" when an env of configuration `a` may restore a snapshot of `b`, else the first field that
// differs ("max_actions", "noise.depth_sigma_base", ...)
std::string env_config_difference(const EnvConfig& a, const EnvConfig& b);

}  // namespace laxray
