#pragma once
// The simulator as an environment the caller steps: reset to a scene, observe, push, observe
// again. This is the whole loop of a rollout (bench/rollout.cpp runs its policies through it),
// so a step loop written against Env reproduces `laxray bench` bit for bit.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "laxray/base/action.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/noise.hpp"
#include "laxray/engine/pick_place.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/engine/scene.hpp"

namespace laxray {

class Renderer;
struct Frame;
struct EnvSnapshot;  // engine/env_snapshot.hpp (privileged)

struct EnvConfig {
  int max_actions = kDefaultMaxActions;  // pushes before done() (Table I: 10)
  double reveal = kDefaultReveal;        // visible fraction that counts as revealed
  NoiseModel noise;    // sensor noise on observe() (all zero: none); key = the reset's key
  bool shade = false;  // shade the rendered frame (colour pictures; not needed to observe)
  // after a push, re-trace only the pixels it can have changed (the moved objects' old and new
  // screen rectangles, Renderer::render_regions); the frame, the visible fraction and the
  // observation equal a full render's bit for bit (tests/test_incremental_render.cpp). false: a
  // full render every step (the reference, and the benchmark's baseline)
  bool incremental_render = true;
  // privileged: a push may name an object the last observation does not show (the optimum,
  // privileged/optimal.hpp, plans on the true state and pushes hidden objects its blade reaches);
  // never for a policy, which pushes what it saw
  bool allow_unseen_labels = false;
};

// what one push or pick-and-place did in the simulator
struct EnvStep {
  ActionKind kind = ActionKind::kPush;
  int object = -1;  // simulator object pushed or picked (-1: the label showed none, no action)
  double actual_distance = 0;  // signed distance it actually moved (m)
  int carried = 0;             // objects that moved, the pushed one included
  // the push's chain (the pushed object first, then those it met, in contact order; for a push
  // that moved nothing, the objects in contact up to what blocked it) and why it ended
  std::vector<int> chain;
  PushResult::Stop stop = PushResult::Stop::kCompleted;
  // a pick-and-place's outcome (kPlaced: it moved; otherwise nothing moved), why it failed in
  // words, and what the object rests on after the step (-1: the floor)
  PickPlaceResult::Outcome outcome = PickPlaceResult::Outcome::kPlaced;
  std::string reason;
  int support = -1;
  double visible_fraction = 0;  // of the target, after the step
  bool done = false;            // revealed or the action budget spent
};

class Env {
 public:
  explicit Env(EnvConfig config = {});
  ~Env();
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;

  // a generated scene: generate_scene(generator with `occluders`, seed); the seed is also the
  // noise key. With a bench's scene seed (bench_scene_seed) this is that Table I scene.
  void reset(uint64_t seed, int occluders, const GeneratorConfig& generator = {});
  // a given scene (copied), with the noise stream key `noise_key`
  void reset(const Scene& scene, uint64_t noise_key);

  // what the robot sees now (noise applied when configured); the last observation is kept to
  // map a noisy mask back to an object in step()
  Observation observe();
  // execute `push` (its label and signed distance) on the true geometry; the label is read in
  // the last observe()'s labels. laxray::Error (and nothing changes) when check_push refuses it.
  EnvStep step(const PushAction& push);
  // Throws laxray::Error when step(push) would be refused: before reset, after done(), without
  // an observe() since the last reset or step, a label the last observation does not show (0 is
  // no object), or a distance that is not finite.
  void check_push(const PushAction& push) const;
  // execute a pick-and-place (engine/pick_place.hpp) on the true geometry: the labels are read
  // in the last observe()'s labels, the seen-free test in its depth. A pick-and-place that fails
  // moves nothing and counts as a step (EnvStep::outcome says why). laxray::Error (and nothing
  // changes) when check_pick_place refuses it.
  EnvStep step(const PickPlaceAction& pick_place);
  // Throws laxray::Error when step(pick_place) would be refused: as check_push for the state of
  // the env and the label; also the target's label picked, a translation that is not finite,
  // and a new support (onto) that the last observation does not show or that is the target.
  void check_pick_place(const PickPlaceAction& pick_place) const;
  // either kind, by its tag
  EnvStep step(const Action& action);
  void check_action(const Action& action) const;

  bool ready() const { return ready_; }  // reset at least once

  double visible_fraction() const { return visible_; }
  int steps() const { return steps_; }
  bool revealed() const { return visible_ >= config_.reveal; }
  bool done() const { return revealed() || steps_ >= config_.max_actions; }
  const EnvConfig& config() const { return config_; }

  // the hidden state is behind env_scene / env_state (engine/env_privileged.hpp)
  const SceneModel& view_model() const;  // the model the camera renders (jittered camera)
  const Frame& frame() const;            // the last rendered frame
  // 4x4 tiles re-traced by the last step (the whole image's tile count after a full render)
  int last_traced_tiles() const { return traced_tiles_; }

 private:
  // render the whole frame at state_, and the target's pixels alone
  void look();
  // after a push or pick-and-place from `before` to state_: re-trace the moved objects' pixels only
  void look_after_step(const SceneState& before);
  void update_visible();
  // the refusals every step shares: reset, not done, observed
  void check_steppable() const;
  // the simulator object behind an observation label (-1: none)
  int object_behind(uint8_t label) const;

  EnvConfig config_;
  Scene scene_;
  SceneModel jittered_;  // the scene's model with the true (jittered) camera, when noisy
  bool noisy_ = false, jitter_ = false, ready_ = false;
  uint64_t noise_key_ = 0;
  SceneState state_;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<Frame> frame_;
  std::vector<uint8_t> last_labels_;  // (height x width) labels of the last observation
  std::vector<float> last_depth_;     // its depth, when noisy (else the frame's)
  bool observed_ = false;             // observe() since the last reset or step
  uint64_t episode_ = 0;              // Observation::episode of this reset (never 0)
  uint64_t resets_ = 0;
  double visible_ = 0;
  friend const Scene& env_scene(const Env& env);
  friend const SceneState& env_state(const Env& env);
  // the whole state, saved and restored for planners (engine/env_snapshot.hpp, privileged)
  friend EnvSnapshot save_env_snapshot(const Env& env);
  friend void restore_env_snapshot(Env& env, const EnvSnapshot& snapshot);
  int target_alone_ = 0;  // pixels of the target rendered alone at state_
  int traced_tiles_ = 0;
  int steps_ = 0;
};

}  // namespace laxray
