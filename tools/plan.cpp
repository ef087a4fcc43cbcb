#include "laxray/tools/plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/base/hash.hpp"
#include "laxray/bench/bench_options.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/io/image_io.hpp"
#include "laxray/io/options_json.hpp"
#include "laxray/io/policy_state.hpp"
#include "laxray/io/scene_io.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/tools/filmstrip.hpp"

namespace laxray {

namespace {

double positive(const Json& j, const char* key, const std::string& path) {
  const double v = get_number(j, key, path);
  if (!(v > 0)) throw Error(path + "." + key + " must be a positive finite number");
  return v;
}

Json vec3(const double* v) {
  return Json::array({v[0], v[1], v[2]});
}

// the oracle's keys: the bench's tables (one range per key)
const OptionTable<PlanSetup>& plan_oracle_table() {
  static const OptionTable<PlanSetup> table = [] {
    OptionTable<PlanSetup> t;
    t.include(&PlanSetup::grid, pose_grid_table())
        .include(&PlanSetup::occupancy, occupancy_option_table());
    return t;
  }();
  return table;
}

}  // namespace

PlanSetup plan_setup_from_json(const Json& j, const std::string& src) {
  check_keys(j,
             {"format", "description", "comment", "camera", "shelf", "target", "blade",
              "min_push_distance", "reveal", "oracle", "segmentation"},
             src);
  if (!j.contains("format") || j["format"] != kSetupFormat)
    throw Error(src + ": format must be \"" + kSetupFormat + "\"" +
                (j.contains("format") ? " (got " + j["format"].dump() + ")" : ""));
  PlanSetup s;
  s.camera = camera_from_json(require_key(j, "camera", src), src + ".camera");
  const std::string cp = src + ".camera";
  if (s.camera.width < 1 || s.camera.height < 1 || s.camera.width > 8192 || s.camera.height > 8192)
    throw Error(cp + ".width and " + cp + ".height must be in [1, 8192] pixels");
  if (!(s.camera.fx > 0) || !(s.camera.fy > 0) || !std::isfinite(s.camera.fx) ||
      !std::isfinite(s.camera.fy))
    throw Error(cp + ".fx and " + cp + ".fy must be positive finite numbers");
  s.shelf = shelf_from_json(require_key(j, "shelf", src), src + ".shelf");
  for (const char* k : {"width", "depth", "height", "wall_thickness"})
    positive(j["shelf"], k, src + ".shelf");
  const Json& t = require_key(j, "target", src);
  check_keys(t, {"width", "depth", "height"}, src + ".target");
  s.target = {positive(t, "width", src + ".target"), positive(t, "depth", src + ".target"),
              positive(t, "height", src + ".target")};
  if (j.contains("blade")) {
    const Json& b = j["blade"];
    check_keys(b, {"thickness", "height"}, src + ".blade");
    if (b.contains("thickness")) s.blade_thickness = positive(b, "thickness", src + ".blade");
    if (b.contains("height")) s.candidates.blade_height = positive(b, "height", src + ".blade");
  }
  s.candidates.min_push_distance =
      get_number_or(j, "min_push_distance", src, s.candidates.min_push_distance);
  if (!(s.candidates.min_push_distance >= 0)) throw Error(src + ".min_push_distance must be >= 0");
  s.reveal = get_number_or(j, "reveal", src, s.reveal);
  OptionValue reveal;
  reveal.real = s.reveal;
  protocol_spec("reveal", src).check(reveal, src + ".reveal");
  if (j.contains("oracle"))
    apply_options_json(plan_oracle_table(), s, j["oracle"], src + ".oracle", "oracle");
  if (j.contains("segmentation")) {
    const Json& g = j["segmentation"];
    const std::string p = src + ".segmentation";
    check_keys(g,
               {"shelf_tolerance", "edge_threshold", "min_pixels", "hue_min", "hue_max",
                "saturation_min", "value_min"},
               p);
    SegmentationOptions& o = s.segmentation;
    o.shelf_tolerance = get_number_or(g, "shelf_tolerance", p, o.shelf_tolerance);
    o.edge_threshold = get_number_or(g, "edge_threshold", p, o.edge_threshold);
    o.min_pixels = get_int_or(g, "min_pixels", p, o.min_pixels);
    o.hue_min = get_number_or(g, "hue_min", p, o.hue_min);
    o.hue_max = get_number_or(g, "hue_max", p, o.hue_max);
    o.saturation_min = get_number_or(g, "saturation_min", p, o.saturation_min);
    o.value_min = get_number_or(g, "value_min", p, o.value_min);
    try {
      validate_segmentation_options(o);
    } catch (const Error& e) {
      throw Error(src + "." + e.what());
    }
  }
  return s;
}

Json plan_setup_to_json(const PlanSetup& s) {
  const SegmentationOptions& g = s.segmentation;
  return Json{{"format", kSetupFormat},
              {"camera", camera_to_json(s.camera)},
              {"shelf", shelf_to_json(s.shelf)},
              {"target",
               {{"width", s.target.width}, {"depth", s.target.depth}, {"height", s.target.height}}},
              {"blade", {{"thickness", s.blade_thickness}, {"height", s.candidates.blade_height}}},
              {"min_push_distance", s.candidates.min_push_distance},
              {"reveal", s.reveal},
              {"oracle", options_to_json(plan_oracle_table(), s)},
              {"segmentation",
               {{"shelf_tolerance", g.shelf_tolerance},
                {"edge_threshold", g.edge_threshold},
                {"min_pixels", g.min_pixels},
                {"hue_min", g.hue_min},
                {"hue_max", g.hue_max},
                {"saturation_min", g.saturation_min},
                {"value_min", g.value_min}}}};
}

PlanSetup plan_setup_for_scene(const Scene& scene) {
  PlanSetup s;
  s.camera = scene.model.camera;
  s.shelf = scene.model.shelf;
  s.target = scene_target_shape(scene.model);
  s.blade_thickness = scene.model.blade_thickness;
  return s;
}

namespace {

void check_image_size(const PlanSetup& setup, const std::string& path, int w, int h) {
  const int W = setup.camera.width, H = setup.camera.height;
  if (w != W || h != H)
    throw Error(path + ": image is " + std::to_string(w) + "x" + std::to_string(h) +
                " but the set-up's camera is " + std::to_string(W) + "x" + std::to_string(H));
}

// --labels given: the engine's convention, 0 background, 1 shelf, >= 2 objects; the target is
// --target-label's pixels or the colour image's green ones
void segment_from_labels(const PlanRequest& rq, const PlanSetup& setup, const Image8& color,
                         Observation& obs) {
  const int W = setup.camera.width, H = setup.camera.height;
  const size_t n = static_cast<size_t>(W) * H;
  const Image8 seg = read_png8(rq.labels, 1);
  check_image_size(setup, rq.labels, seg.width, seg.height);
  if (rq.target_label >= 0) {
    if (rq.target_label < 2 || rq.target_label > 255)
      throw Error("--target-label must be in [2, 255] (got " + std::to_string(rq.target_label) +
                  ")");
    obs.target_mask.assign(n, 0);
    for (size_t p = 0; p < n; ++p) obs.target_mask[p] = seg.data[p] == rq.target_label;
  } else if (!color.data.empty()) {
    obs.target_mask = segment_target_hsv(color.data, W, H, setup.segmentation);
  } else {
    throw Error("--labels needs --target-label or --color (to find the target)");
  }
  obs.labels.assign(n, kNoObject);
  for (size_t p = 0; p < n; ++p)
    if (seg.data[p] >= 2 && !obs.target_mask[p]) obs.labels[p] = seg.data[p];
}

// the request's images as an observation, all read and checked before anything is decided
struct PlanInputs {
  Observation obs;
  Image8 color;  // empty without --color
  std::string segmentation_source;
};
PlanInputs read_plan_inputs(const PlanRequest& rq, const PlanSetup& setup) {
  const int W = setup.camera.width, H = setup.camera.height;
  const size_t n = static_cast<size_t>(W) * H;
  PlanInputs in;
  Observation& obs = in.obs;
  obs.camera = setup.camera;
  obs.shelf = setup.shelf;
  obs.target = setup.target;
  obs.blade_thickness = setup.blade_thickness;
  obs.reveal = setup.reveal;
  int w = 0, h = 0;
  obs.depth = read_depth_png(rq.depth, w, h);
  check_image_size(setup, rq.depth, w, h);
  if (!rq.color.empty()) {
    in.color = read_png8(rq.color, 3);
    check_image_size(setup, rq.color, in.color.width, in.color.height);
  }
  if (!rq.labels.empty()) {
    segment_from_labels(rq, setup, in.color, obs);
    in.segmentation_source = "labels";
  } else {
    if (rq.target_label >= 0) throw Error("--target-label needs --labels");
    obs.target_mask = in.color.data.empty()
                          ? std::vector<uint8_t>(n, 0)
                          : segment_target_hsv(in.color.data, W, H, setup.segmentation);
    const std::vector<float> empty = empty_shelf_depth(setup.camera, setup.shelf);
    obs.labels = segment_depth_edges(obs.depth, empty, obs.target_mask, W, H, setup.segmentation);
    in.segmentation_source = "depth_edges";
  }
  validate_observation(obs);
  return in;
}

// the policy's memory and step from the state file (a fresh search when it does not exist)
struct PlanState {
  PolicyState memory;  // empty: a fresh search
  bool restored = false;
  int step = 0;
};
PlanState read_plan_state(const PlanRequest& rq, const std::string& policy_name,
                          const std::string& setup_hash) {
  PlanState state;
  if (!std::filesystem::exists(rq.state)) return state;
  const Json st = read_json_file(rq.state);
  if (st.is_object() && st.value("format", Json()) == "laxray.plan-state/1")
    throw Error(rq.state +
                ": a state file of an earlier laxray (laxray.plan-state/1, one memory "
                "layout for every policy); start the search with a new state file");
  if (!st.is_object() || st.value("format", Json()) != kPlanStateFormat)
    throw Error(rq.state + ": not a plan state file (format " + kPlanStateFormat + ")");
  const std::string p = get_string(st, "policy", rq.state);
  if (p != policy_name)
    throw Error(rq.state + ": state of policy " + p + ", not " + policy_name +
                " (use a new state file per search)");
  if (get_string(st, "setup_hash", rq.state) != setup_hash)
    throw Error(rq.state + ": written with another set-up than " + rq.setup +
                " (use a new state file per search)");
  state.step = get_int(st, "step", rq.state);
  if (state.step < 0) throw Error(rq.state + ".step must be >= 0");
  state.memory = policy_state_from_json(require_key(st, "memory", rq.state), rq.state + ".memory");
  state.restored = true;
  return state;
}

// has the target been revealed? seen pixels / pixels of the target rendered alone at the pose
// its seen surface suggests (lateral centre of the seen pixels, front at the nearest seen
// depth): the depth matters most, and the front face is what is seen first
double estimate_visible(const Observation& obs, int seen) {
  const SceneEstimate e = estimate_objects(obs);
  if (!e.target_seen) return 0;
  const double half = 0.5 * obs.target.width, W2 = 0.5 * obs.shelf.width;
  const double x = std::clamp(0.5 * (e.target.x_min + e.target.x_max), -W2 + half, W2 - half);
  const double z = e.target.z_front + 0.5 * obs.target.depth;
  std::vector<Vec2> fp = box_footprint(obs.target.width, obs.target.depth);
  for (Vec2& v : fp) {
    v.x += x;
    v.z += z;
  }
  const PinholeCamera cam(obs.camera);
  const PolygonView view{fp.data(), fp.size()};
  const PixelRect rect = prism_screen_rect(cam, view, obs.target.height);
  std::vector<float> alone;
  render_prism_depth(cam, make_prism(view, obs.target.height), rect, alone);
  int pixels = 0;
  for (float d : alone) pixels += d > 0;
  return pixels > 0 ? std::min(1.0, static_cast<double>(seen) / pixels) : 0.0;
}

// the objects the robot sees, as plan.json's "masks"
Json masks_json(const SceneEstimate& est) {
  Json masks = Json::array();
  for (const ObjectEstimate& o : est.objects)
    masks.push_back({{"mask_id", o.label},
                     {"pixels", o.pixels},
                     {"columns", {o.u_min, o.u_max}},
                     {"x_shelf", {o.x_min, o.x_max}},
                     {"z_front_shelf", o.z_front}});
  return masks;
}

// plan.json's "push" and "message" for a decided push
void describe_push(const PushAction& a, const Camera& camera, Json& plan) {
  const PinholeCamera cam(camera);
  // the push direction (unit, along the shelf's x axis) in both frames
  const double dir_shelf[3] = {a.distance >= 0 ? 1.0 : -1.0, 0, 0};
  double dir_camera[3];
  for (int r = 0; r < 3; ++r)  // camera-from-world = R^T
    dir_camera[r] = cam.R[0 * 3 + r] * dir_shelf[0] + cam.R[1 * 3 + r] * dir_shelf[1] +
                    cam.R[2 * 3 + r] * dir_shelf[2];
  plan["status"] = "push";
  plan["push"] = {{"mask_id", a.label},
                  {"blade_side", a.side < 0 ? "left" : "right"},
                  {"distance", a.distance},
                  {"q_shelf", vec3(a.q_shelf)},
                  {"q_camera", vec3(a.q_camera)},
                  {"direction_shelf", vec3(dir_shelf)},
                  {"direction_camera", vec3(dir_camera)},
                  {"predicted_pixel_shift", a.pixel_shift}};
  char line[256];
  std::snprintf(line, sizeof line,
                "push mask %d by %+.4f m along the shelf's x axis (blade at its %s edge, "
                "q_shelf = (%.4f, %.4f, %.4f) m)",
                a.label, a.distance, a.side < 0 ? "left" : "right", a.q_shelf[0], a.q_shelf[1],
                a.q_shelf[2]);
  plan["message"] = line;
}

// a pick-and-place into plan.json (the suction tool, docs/stacked.md)
void describe_pick_place(const PickPlaceAction& a, Json& plan) {
  plan["status"] = "pick_place";
  plan["push"] = nullptr;
  plan["pick_place"] = {
      {"mask_id", a.label}, {"translation_shelf", {a.dx, a.dz}}, {"onto_mask_id", a.onto}};
  char line[256];
  std::snprintf(line, sizeof line,
                "pick mask %d, move it by (%+.4f, %+.4f) m along the shelf's x and z axes and "
                "set it on %s",
                a.label, a.dx, a.dz,
                a.onto == kNoObject ? "the floor" : ("mask " + std::to_string(a.onto)).c_str());
  plan["message"] = line;
}

// the policy's decision into plan.json and the picture's frame
void decide_plan(const PlanSetup& setup, const std::string& policy_name, const PolicyOptions& po,
                 const Observation& obs, const std::string& state_path, PlanState& state,
                 size_t objects_seen, Json& plan, StepFrame& frame) {
  auto cache =
      std::make_shared<const SilhouetteCache>(obs.camera, obs.shelf, obs.target, setup.grid);
  OraclePerception perception(setup.grid, setup.occupancy, cache);
  std::unique_ptr<Policy> policy = make_policy(policy_name, perception, po);
  if (state.restored) policy->restore_state(state.memory, state_path + ".memory");
  const Decision d = policy->decide(obs);
  state.memory = policy->save_state();
  plan["candidates"] = d.candidates;
  plan["entropy"] = d.entropy;
  plan["score"] = d.score;
  plan["consistent_poses"] = d.consistent_poses;
  plan["distributions"] = {
      {"p1d", d.p1d}, {"history_before", d.history_before}, {"history_after", d.history_after}};
  frame.p1d = d.p1d;
  frame.history_before = d.history_before;
  frame.history_after = d.history_after;
  frame.has_action = d.has_action;
  frame.kind = d.kind;
  frame.action = d.action;
  frame.pick_place = d.pick_place;
  if (d.has_action && d.kind == ActionKind::kPickPlace) {
    describe_pick_place(d.pick_place, plan);
  } else if (d.has_action) {
    describe_push(d.action, setup.camera, plan);
  } else {
    plan["status"] = "no_action";
    plan["push"] = nullptr;
    plan["message"] = "no action possible: no candidate push is left (" +
                      std::to_string(objects_seen) + " objects seen)";
  }
}

}  // namespace

PlanOutcome run_plan(const PlanRequest& rq) {
  // inputs, all read and checked before anything is decided or written
  const PlanSetup setup = plan_setup_from_json(read_json_file(rq.setup), rq.setup);
  const int W = setup.camera.width, H = setup.camera.height;
  const size_t n = static_cast<size_t>(W) * H;
  const PlanInputs in = read_plan_inputs(rq, setup);
  const Observation& obs = in.obs;
  // the policy (unknown: an error before anything else) and its state
  OraclePerception probe;
  PolicyOptions po;
  po.candidates = setup.candidates;
  po.horizon = rq.horizon;
  const std::string policy_name = canonical_policy_name(rq.policy, rq.horizon);
  (void)make_policy(policy_name, probe, po);
  const std::string setup_hash = hex16(fnv1a(plan_setup_to_json(setup).dump()));
  PlanState state = read_plan_state(rq, policy_name, setup_hash);

  int seen = 0;
  for (uint8_t t : obs.target_mask) seen += t != 0;
  const double visible = estimate_visible(obs, seen);
  PlanOutcome out;
  Json plan{{"format", kPlanFormat},
            {"policy", policy_name},
            {"step", state.step},
            {"inputs",
             {{"setup", rq.setup},
              {"depth", rq.depth},
              {"color", rq.color.empty() ? Json(nullptr) : Json(rq.color)},
              {"labels", rq.labels.empty() ? Json(nullptr) : Json(rq.labels)},
              {"state", rq.state}}},
            {"segmentation", in.segmentation_source},
            {"target_seen_pixels", seen},
            {"target_visible_estimate", visible}};
  const SceneEstimate est = estimate_objects(obs);
  plan["masks"] = masks_json(est);
  StepFrame frame;
  frame.depth = obs.depth;
  frame.rgb = !in.color.data.empty() ? in.color.data : depth_to_image(obs.depth, W, H).data;
  if (visible >= setup.reveal) {
    plan["status"] = "revealed";
    plan["message"] = "target already revealed (estimated visible fraction " +
                      std::to_string(visible) + " >= " + std::to_string(setup.reveal) +
                      "): no push needed";
    plan["push"] = nullptr;
  } else {
    decide_plan(setup, policy_name, po, obs, rq.state, state, est.objects.size(), plan, frame);
    out.write_state = true;
    out.state = Json{{"format", kPlanStateFormat},
                     {"policy", policy_name},
                     {"setup_hash", setup_hash},
                     {"step", state.step + 1},
                     {"memory", policy_state_to_json(state.memory)}};
  }
  out.summary = policy_name + " step " + std::to_string(state.step) + ": " +
                plan["message"].get<std::string>();
  out.plan = std::move(plan);
  out.picture = filmstrip_column(setup.camera, frame);
  out.labels = {W, H, 1, obs.labels};
  out.target_mask = {W, H, 1, std::vector<uint8_t>(n, 0)};
  for (size_t p = 0; p < n; ++p) out.target_mask.data[p] = obs.target_mask[p] ? 255 : 0;
  return out;
}

}  // namespace laxray
