#include "laxray/engine/env.hpp"

#include <cmath>
#include <cstring>
#include <string>

#include "laxray/base/error.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/engine/renderer.hpp"

namespace laxray {

namespace {

// the occluder most pixels of a (noisy) mask truly show, -1 when it shows none
int object_behind_mask(const SceneModel& model, const Frame& frame,
                       const std::vector<uint8_t>& labels, uint8_t label) {
  std::vector<int> count(256, 0);
  for (size_t p = 0; p < labels.size(); ++p)
    if (labels[p] == label) ++count[frame.seg[p]];
  int best = -1, most = 0;
  for (size_t i = 0; i < model.object_count(); ++i) {
    const int c = count[seg_id_of_object(static_cast<int>(i))];
    if (static_cast<int>(i) != model.target && c > most) {
      most = c;
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace

Env::Env(EnvConfig config) : config_(std::move(config)), frame_(std::make_unique<Frame>()) {
  if (config_.max_actions < 0) throw Error("rollout: max_actions must be >= 0");
  if (!(config_.reveal > 0 && config_.reveal <= 1))
    throw Error("rollout: reveal must be in (0, 1]");
}

Env::~Env() = default;

void Env::reset(uint64_t seed, int occluders, const GeneratorConfig& generator) {
  GeneratorConfig g = generator;
  g.occluders = occluders;
  reset(generate_scene(g, seed), seed);
}

void Env::reset(const Scene& scene, uint64_t noise_key) {
  scene_ = scene;
  noise_key_ = noise_key;
  state_ = scene_.state;
  noisy_ = config_.noise.enabled();
  // with camera jitter the true camera differs from the calibrated one the policy believes
  jitter_ = noisy_ && config_.noise.jitters_camera();
  if (jitter_) {
    jittered_ = scene_.model;
    jittered_.camera = jitter_camera(scene_.model.camera, config_.noise, noise_key);
  }
  renderer_ = std::make_unique<Renderer>(view_model());
  steps_ = 0;
  last_labels_.clear();
  observed_ = false;
  // an id per reset of this env, from its key: deterministic, and 0 stays "unknown"
  episode_ = stream_key(noise_key, {++resets_}) | 1;
  ready_ = true;
  look();
}

const SceneModel& Env::view_model() const {
  return jitter_ ? jittered_ : scene_.model;
}

const Frame& Env::frame() const {
  return *frame_;
}

void Env::look() {
  renderer_->set_state(state_);
  renderer_->render(*frame_, config_.shade);
  const Camera& k = view_model().camera;
  traced_tiles_ = ((k.width + 3) / 4) * ((k.height + 3) / 4);
  target_alone_ = target_alone_pixels(view_model(), state_);
  update_visible();
}

// the target's visible fraction from the frame (target_visible_fraction's formula)
void Env::update_visible() {
  visible_ = target_alone_ == 0
                 ? 0.0
                 : visible_fraction_of(target_frame_pixels(view_model(), *frame_), target_alone_);
}

void Env::look_after_step(const SceneState& before) {
  const SceneModel& m = view_model();
  // a pixel's ray can change only where it meets a moved object before or after the push
  std::vector<PixelRect> rects;
  bool target_moved = false;
  for (size_t i = 0; i < m.object_count(); ++i) {
    if (before.x[i] == state_.x[i] && before.z[i] == state_.z[i] &&
        before.yaw[i] == state_.yaw[i] && support_of(before, i) == support_of(state_, i))
      continue;
    target_moved |= static_cast<int>(i) == m.target;
    rects.push_back(object_pixel_rect(m, before, i));
    rects.push_back(object_pixel_rect(m, state_, i));
  }
  traced_tiles_ = 0;
  if (rects.empty()) return;  // nothing moved: the frame is this state's
  renderer_->set_state(state_);
  traced_tiles_ = renderer_->render_regions(*frame_, rects, config_.shade);
  if (target_moved) target_alone_ = target_alone_pixels(m, state_);
  update_visible();
}

Observation Env::observe() {
  if (!ready_) throw Error("env: observe() before reset()");
  Observation obs = make_observation(view_model(), *frame_);
  if (noisy_) {
    // the policy believes the calibrated camera
    obs.camera = scene_.model.camera;
    apply_observation_noise(obs, config_.noise, noise_key_, steps_);
  }
  obs.reveal = config_.reveal;
  obs.episode = episode_;
  obs.step = steps_;
  last_labels_ = obs.labels;
  if (noisy_) last_depth_ = obs.depth;
  observed_ = true;
  return obs;
}

void Env::check_steppable() const {
  if (!ready_) throw Error("env: step() before reset()");
  if (done()) throw Error("env: step() after done() (revealed or the action budget spent)");
  if (!observed_) throw Error("env: step() without an observe() since the last reset or step");
}

void Env::check_push(const PushAction& push) const {
  check_steppable();
  if (!std::isfinite(push.distance))
    throw Error("env: push.distance must be finite (got " + std::to_string(push.distance) + ")");
  // a policy pushes what it saw: the label must be in the last observation's labels
  if (push.label == kNoObject)
    throw Error("env: push.label 0 names no object (labels are the observation's, >= 1)");
  if (!config_.allow_unseen_labels &&
      std::memchr(last_labels_.data(), push.label, last_labels_.size()) == nullptr)
    throw Error("env: push.label " + std::to_string(push.label) +
                " is not shown in the last observation");
}

int Env::object_behind(uint8_t label) const {
  return noisy_ ? object_behind_mask(view_model(), *frame_, last_labels_, label)
                : object_of_label(label);
}

EnvStep Env::step(const PushAction& push) {
  check_push(push);
  observed_ = false;
  EnvStep s;
  s.object = object_behind(push.label);
  const SceneState before = state_;
  if (s.object >= 0) {
    const PushResult pushed = push_lateral(scene_.model, state_, s.object, push.distance);
    s.actual_distance = push.distance >= 0 ? pushed.moved : -pushed.moved;
    s.carried = static_cast<int>(pushed.carried.size());
    s.chain = pushed.carried;
    s.stop = pushed.stop;
  }
  ++steps_;
  if (config_.incremental_render)
    look_after_step(before);
  else
    look();
  s.visible_fraction = visible_;
  s.done = done();
  return s;
}

void Env::check_pick_place(const PickPlaceAction& a) const {
  check_steppable();
  if (!std::isfinite(a.dx))
    throw Error("env: pick_place.dx must be finite (got " + std::to_string(a.dx) + ")");
  if (!std::isfinite(a.dz))
    throw Error("env: pick_place.dz must be finite (got " + std::to_string(a.dz) + ")");
  if (a.label == kNoObject)
    throw Error("env: pick_place.label 0 names no object (labels are the observation's, >= 1)");
  const uint8_t target = seg_id_of_object(scene_.model.target);
  if (a.label == target) throw Error("env: pick_place.label names the target, never picked");
  auto shown = [&](uint8_t label) {
    return config_.allow_unseen_labels ||
           std::memchr(last_labels_.data(), label, last_labels_.size()) != nullptr;
  };
  if (!shown(a.label))
    throw Error("env: pick_place.label " + std::to_string(a.label) +
                " is not shown in the last observation");
  if (a.onto == target)
    throw Error("env: pick_place.onto names the target (nothing rests on the target)");
  if (a.onto != kNoObject && !shown(a.onto))
    throw Error("env: pick_place.onto " + std::to_string(a.onto) +
                " is not shown in the last observation (0: the floor)");
}

EnvStep Env::step(const PickPlaceAction& a) {
  check_pick_place(a);
  observed_ = false;
  EnvStep s;
  s.kind = ActionKind::kPickPlace;
  const int n = static_cast<int>(scene_.model.object_count());
  auto in_scene = [n](int i) { return i >= 0 && i < n ? i : -1; };
  s.object = in_scene(object_behind(a.label));
  const int support = a.onto == kNoObject ? -1 : in_scene(object_behind(a.onto));
  const SceneState before = state_;
  if (s.object < 0 || (a.onto != kNoObject && support < 0)) {
    s.outcome = PickPlaceResult::Outcome::kMissed;
    s.reason = s.object < 0 ? "the picked mask shows no object" : "the onto mask shows no object";
  } else {
    // the last observation as the true camera took it
    Observation seen;
    seen.camera = view_model().camera;
    seen.depth = noisy_ ? last_depth_ : frame_->depth;
    seen.labels = last_labels_;  // where it showed the picked object (its own body is free)
    const PickPlaceResult r =
        pick_and_place(scene_.model, state_, s.object, {a.dx, a.dz}, support, seen);
    s.outcome = r.outcome;
    s.reason = r.reason;
    if (r.outcome == PickPlaceResult::Outcome::kPlaced) {
      s.carried = 1;
      s.chain = {s.object};
    }
  }
  if (s.object >= 0) s.support = support_of(state_, static_cast<size_t>(s.object));
  ++steps_;
  if (config_.incremental_render)
    look_after_step(before);
  else
    look();
  s.visible_fraction = visible_;
  s.done = done();
  return s;
}

EnvStep Env::step(const Action& a) {
  return a.kind == ActionKind::kPickPlace ? step(a.pick_place) : step(a.push);
}

void Env::check_action(const Action& a) const {
  if (a.kind == ActionKind::kPickPlace)
    check_pick_place(a.pick_place);
  else
    check_push(a.push);
}

}  // namespace laxray
