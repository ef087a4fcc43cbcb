#include "engine/rollout.hpp"

#include <chrono>
#include <cstdio>

#include "engine/error.hpp"
#include "engine/observe.hpp"
#include "engine/push.hpp"
#include "engine/renderer.hpp"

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

RolloutResult run_rollout(const Scene& scene, Policy& policy, const RolloutConfig& config) {
  if (config.max_actions < 0) throw Error("rollout: max_actions must be >= 0");
  if (!(config.reveal > 0 && config.reveal <= 1)) throw Error("rollout: reveal must be in (0, 1]");
  const auto start = std::chrono::steady_clock::now();
  RolloutResult r;
  r.policy = policy.name();
  SceneState state = scene.state;
  const bool noisy = config.noise && config.noise->enabled();
  // with camera jitter the true camera differs from the calibrated one the policy believes
  SceneModel jittered;
  if (noisy && config.noise->jitters_camera()) {
    jittered = scene.model;
    jittered.camera = jitter_camera(scene.model.camera, *config.noise, config.noise_key);
  }
  const SceneModel& view = noisy && config.noise->jitters_camera() ? jittered : scene.model;
  Renderer renderer(view);
  Frame frame;
  PolicyMemory memory;
  auto look = [&] {
    renderer.set_state(state);
    renderer.render(frame, config.keep_frames);
    return target_visible_fraction(view, state, frame);
  };
  auto keep = [&](const Decision* d) {
    if (!config.keep_frames) return;
    StepFrame f;
    f.depth = frame.depth;
    colorize(view, frame, f.rgb);
    if (d) {
      f.p1d = d->p1d;
      f.history_before = d->history_before;
      f.history_after = d->history_after;
      f.has_action = d->has_action;
      f.action = d->action;
      f.score = d->score;
    }
    r.frames.push_back(std::move(f));
  };

  double visible = r.initial_visible_fraction = look();
  r.termination = "budget";
  while (true) {
    if (visible >= config.reveal) {
      r.termination = "revealed";
      break;
    }
    if (static_cast<int>(r.steps.size()) >= config.max_actions) break;
    // the policy sees only the observation
    Observation obs = make_observation(view, frame);
    if (noisy) {
      obs.camera = scene.model.camera;
      apply_observation_noise(obs, *config.noise, config.noise_key,
                              static_cast<int>(r.steps.size()));
    }
    if (config.true_prediction) config.true_prediction->set_root(state, obs);
    const auto t0 = std::chrono::steady_clock::now();
    const Decision d = policy.decide(obs, memory);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    keep(&d);
    if (!d.has_action) {
      r.termination = "no_action";
      break;
    }
    // the simulator executes the push on the true geometry
    StepRecord s;
    s.action = d.action;
    s.object = noisy ? object_behind_mask(view, frame, obs.labels, d.action.label)
                     : object_of_label(d.action.label);
    if (s.object >= 0) {
      const PushResult pushed = push_lateral(scene.model, state, s.object, d.action.distance);
      s.actual_distance = d.action.distance >= 0 ? pushed.moved : -pushed.moved;
      s.carried = static_cast<int>(pushed.carried.size());
    }
    s.entropy = d.entropy;
    s.candidates = d.candidates;
    s.decision_seconds = dt;
    visible = s.visible_fraction = look();
    r.steps.push_back(s);
  }
  keep(nullptr);
  r.final_visible_fraction = visible;
  r.success = r.termination == "revealed";
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

Json rollout_to_json(const RolloutResult& r, bool with_timing) {
  Json actions = Json::array();
  for (const StepRecord& s : r.steps) {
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
    if (with_timing) a["decision_seconds"] = s.decision_seconds;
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
  const std::string bytes = rollout_to_json(r, false).dump();
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

}  // namespace laxray
