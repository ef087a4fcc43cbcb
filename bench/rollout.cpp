#include "laxray/bench/rollout.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "laxray/base/error.hpp"
#include "laxray/base/hash.hpp"
#include "laxray/engine/env_privileged.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/renderer.hpp"

namespace laxray {

namespace {

// where a pick-and-place takes the object it names (true geometry: pictures only)
void add_pick_place_picture(const Env& env, const Decision& d, StepFrame& f) {
  const SceneModel& m = env_scene(env).model;
  const SceneState& s = env_state(env);
  const int i = object_of_label(d.pick_place.label);
  if (i < 0 || i >= static_cast<int>(m.object_count())) return;
  const size_t k = static_cast<size_t>(i);
  f.pick_footprint = world_footprint(m, s, k);
  for (const Vec2& p : f.pick_footprint)
    f.place_footprint.push_back(p + Vec2{d.pick_place.dx, d.pick_place.dz});
  f.pick_top = base_height(m, s, k) + m.height[k];
  const int on = object_of_label(d.pick_place.onto);
  f.place_top = m.height[k] + (on >= 0 && on < static_cast<int>(m.object_count())
                                   ? base_height(m, s, static_cast<size_t>(on)) +
                                         m.height[static_cast<size_t>(on)]
                                   : 0.0);
}

// the images and distributions of a step, for pictures
StepFrame step_frame(const Env& env, const Decision* d) {
  StepFrame f;
  f.depth = env.frame().depth;
  colorize(env.view_model(), env.frame(), f.rgb);
  if (d) {
    f.p1d = d->p1d;
    f.history_before = d->history_before;
    f.history_after = d->history_after;
    f.has_action = d->has_action;
    f.kind = d->kind;
    f.action = d->action;
    f.pick_place = d->pick_place;
    f.score = d->score;
    if (d->has_action && d->kind == ActionKind::kPickPlace) add_pick_place_picture(env, *d, f);
  }
  return f;
}

}  // namespace

StepRecord step_record(const Decision& d, const EnvStep& e, double decision_seconds) {
  StepRecord s;
  s.kind = d.kind;
  s.action = d.action;
  s.pick_place = d.pick_place;
  s.outcome = e.outcome;
  s.support = e.support;
  s.reason = e.reason;
  s.object = e.object;
  s.actual_distance = e.actual_distance;
  s.carried = e.carried;
  s.visible_fraction = e.visible_fraction;
  s.entropy = d.entropy;
  s.candidates = d.candidates;
  s.decision_seconds = decision_seconds;
  return s;
}

EnvConfig rollout_env_config(const RolloutConfig& config) {
  EnvConfig e;
  e.max_actions = config.max_actions;
  e.reveal = config.reveal;
  if (config.noise) e.noise = *config.noise;
  e.shade = config.keep_frames;
  e.allow_unseen_labels = config.allow_unseen_labels;
  return e;
}

RolloutResult run_rollout(const Scene& scene, Policy& policy, const RolloutConfig& config) {
  Env env(rollout_env_config(config));
  const auto start = std::chrono::steady_clock::now();
  RolloutResult r;
  r.policy = policy.name();
  env.reset(scene, config.noise_key);
  policy.reset();  // a new search
  r.initial_visible_fraction = env.visible_fraction();
  r.termination = "budget";
  while (true) {
    // the threshold tested only before a decision: the budget ends the rollout first, so the
    // observation after its last push is not tested
    if (config.threshold == StepCounting::Threshold::kBeforePush &&
        env.steps() >= config.max_actions)
      break;
    if (env.revealed()) {
      r.termination = "revealed";
      break;
    }
    if (env.done()) break;
    // the policy sees only the observation
    const Observation obs = env.observe();
    if (config.true_prediction) config.true_prediction->set_root(env_state(env), obs);
    if (config.true_belief) config.true_belief->set_state(env_state(env));
    const auto t0 = std::chrono::steady_clock::now();
    const Decision d = policy.decide(obs);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (config.keep_frames) r.frames.push_back(step_frame(env, &d));
    if (!d.has_action) {
      r.termination = "no_action";
      break;
    }
    // the simulator executes the action on the true geometry
    const EnvStep e = env.step(d.chosen());
    r.steps.push_back(step_record(d, e, dt));
    if (config.keep_frames && e.kind == ActionKind::kPickPlace)
      r.frames.back().outcome = pick_place_outcome_name(e.outcome);
    // diagnostics: which objects of the chain the policy could see
    StepRecord& s = r.steps.back();
    if (e.kind == ActionKind::kPush) s.stop = push_stop_name(e.stop);
    s.chain = e.chain;
    for (int i : e.chain) {
      if (i == env_scene(env).model.target) {
        s.target_carried = true;
        continue;
      }
      // memchr: a vectorised scan of the label image, this runs on every step of every rollout
      if (std::memchr(obs.labels.data(), seg_id_of_object(i), obs.labels.size()) == nullptr)
        ++s.chain_unseen;
    }
  }
  if (config.keep_frames) r.frames.push_back(step_frame(env, nullptr));
  r.final_visible_fraction = env.visible_fraction();
  r.success = r.termination == "revealed";
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

int counted_steps(const RolloutResult& r, const StepCounting& counting) {
  int n = counting.final_observation ? 1 : 0;
  for (const StepRecord& s : r.steps)
    if (counting.futile_pushes ||
        (s.kind == ActionKind::kPickPlace ? s.outcome == PickPlaceResult::Outcome::kPlaced
                                          : std::abs(s.actual_distance) >= kFutilePushDistance))
      ++n;
  return n;
}

Json rollout_to_json(const RolloutResult& r, bool with_timing) {
  Json actions = Json::array();
  for (const StepRecord& s : r.steps) {
    // a pick-and-place has its own fields (a push's record is the paper's world's, unchanged)
    if (s.kind == ActionKind::kPickPlace) {
      Json a{{"object", s.object},
             {"kind", "pick_place"},
             {"label", s.pick_place.label},
             {"translation", {s.pick_place.dx, s.pick_place.dz}},
             {"onto", s.pick_place.onto},
             {"outcome", pick_place_outcome_name(s.outcome)},
             {"support", s.support},
             {"objects_moved", s.carried},
             {"candidates", s.candidates},
             {"entropy", s.entropy},
             {"visible_fraction", s.visible_fraction}};
      if (with_timing) {
        a["decision_seconds"] = s.decision_seconds;
        a["reason"] = s.reason;
      }
      actions.push_back(a);
      continue;
    }
    Json a{
        {"object", s.object},
        {"label", s.action.label},
        {"blade_side", s.action.side < 0 ? "left" : "right"},
        {"blade_point_shelf", {s.action.q_shelf[0], s.action.q_shelf[1], s.action.q_shelf[2]}},
        {"blade_point_camera", {s.action.q_camera[0], s.action.q_camera[1], s.action.q_camera[2]}},
        {"requested_distance", s.action.distance},
        {"actual_distance", s.actual_distance},
        {"predicted_pixel_shift", s.action.pixel_shift},
        {"objects_moved", s.carried},
        {"candidates", s.candidates},
        {"entropy", s.entropy},
        {"visible_fraction", s.visible_fraction}};
    // timing and diagnostics: not part of the trace hash
    if (with_timing) {
      a["decision_seconds"] = s.decision_seconds;
      a["stop"] = s.stop;
      a["chain"] = s.chain;
      a["chain_unseen"] = s.chain_unseen;
      a["target_carried"] = s.target_carried;
    }
    actions.push_back(a);
  }
  Json j{{"policy", r.policy},
         {"success", r.success},
         {"termination", r.termination},
         {"steps", r.steps.size()},
         {"initial_visible_fraction", r.initial_visible_fraction},
         {"final_visible_fraction", r.final_visible_fraction},
         {"actions", actions}};
  if (with_timing) j["seconds"] = r.seconds;
  return j;
}

std::string trace_hash(const RolloutResult& r) {
  return hex16(fnv1a(rollout_to_json(r, false).dump()));
}

}  // namespace laxray
