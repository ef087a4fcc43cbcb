#include "laxray/engine/env_snapshot.hpp"

#include <memory>
#include <string>

#include "laxray/base/error.hpp"
#include "laxray/base/options.hpp"
#include "laxray/engine/noise.hpp"

namespace laxray {

namespace {

bool same_value(const OptionValue& a, const OptionValue& b) {
  return a.flag == b.flag && a.integer == b.integer && a.real == b.real && a.seed == b.seed &&
         a.text == b.text;
}

}  // namespace

std::string env_config_difference(const EnvConfig& a, const EnvConfig& b) {
  if (a.max_actions != b.max_actions) return "max_actions";
  if (a.reveal != b.reveal) return "reveal";
  if (a.shade != b.shade) return "shade";
  if (a.incremental_render != b.incremental_render) return "incremental_render";
  if (a.allow_unseen_labels != b.allow_unseen_labels) return "allow_unseen_labels";
  // the noise model through its option table: every key a noise file can set, so a new key is
  // compared without a change here
  for (const auto& row : noise_option_table().rows())
    if (!same_value(row.get(a.noise), row.get(b.noise))) return "noise." + row.spec.key;
  return "";
}

EnvSnapshot save_env_snapshot(const Env& env) {
  EnvSnapshot s;
  s.config = env.config_;
  s.ready = env.ready_;
  s.scene = env.scene_;
  s.jittered = env.jittered_;
  s.noisy = env.noisy_;
  s.jitter = env.jitter_;
  s.noise_key = env.noise_key_;
  s.state = env.state_;
  s.frame = *env.frame_;
  s.last_labels = env.last_labels_;
  s.last_depth = env.last_depth_;
  s.observed = env.observed_;
  s.episode = env.episode_;
  s.resets = env.resets_;
  s.visible = env.visible_;
  s.target_alone = env.target_alone_;
  s.traced_tiles = env.traced_tiles_;
  s.steps = env.steps_;
  return s;
}

void restore_env_snapshot(Env& env, const EnvSnapshot& s) {
  // refused before anything changes
  const std::string differs = env_config_difference(env.config_, s.config);
  if (!differs.empty())
    throw Error("restore: the snapshot's env configuration differs (" + differs + ")");
  env.scene_ = s.scene;
  env.jittered_ = s.jittered;
  env.noisy_ = s.noisy;
  env.jitter_ = s.jitter;
  env.noise_key_ = s.noise_key;
  env.state_ = s.state;
  *env.frame_ = s.frame;
  env.last_labels_ = s.last_labels;
  env.last_depth_ = s.last_depth;
  env.observed_ = s.observed;
  env.episode_ = s.episode;
  env.resets_ = s.resets;
  env.visible_ = s.visible;
  env.target_alone_ = s.target_alone;
  env.traced_tiles_ = s.traced_tiles;
  env.steps_ = s.steps;
  env.ready_ = s.ready;
  // a new renderer on the env's copy of the model (a Renderer keeps a reference to its model),
  // at the restored poses: its hits are exact, so what it renders equals the saved env's
  // renderer's bit for bit, whatever poses that one went through
  if (s.ready) {
    env.renderer_ = std::make_unique<Renderer>(env.view_model());
    env.renderer_->set_state(env.state_);
  } else {
    env.renderer_.reset();
  }
}

}  // namespace laxray
