// laxray plan on images our engine rendered and wrote to disk (the path a real frame takes):
// the same push as the in-process rollout, whole rollouts driven through plan calls, the
// edge/HSV segmentation's agreement, the policy state file, and bad input.
#include <stdlib.h>
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "laxray/bench/rollout.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/noise.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/image_io.hpp"
#include "laxray/io/policy_state.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/tools/plan.hpp"
#include "tests/file_helpers.hpp"
#include "tests/hand_scenes.hpp"

using namespace laxray;
namespace fs = std::filesystem;

using test::slurp;

namespace {

struct TempDir {
  std::string path;
  TempDir() {
    char name[] = "/tmp/laxray_plan_XXXXXX";
    REQUIRE(::mkdtemp(name) != nullptr);
    path = name;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return path + "/" + name; }
};

using CliResult = test::CliRun;

CliResult cli(const TempDir& dir, const std::string& args) {
  return test::run_laxray(dir.path, args);
}

Scene generated(int occluders, uint64_t seed) {
  GeneratorConfig g;
  g.occluders = occluders;
  return generate_scene(g, seed);
}

// what a robot's camera would write: depth.png (mm, 0 = missing), rgb.png, seg.png
struct Images {
  Frame frame;
  Observation obs;  // the in-process observation (float depth)
};
Images write_images(const Scene& scene, const SceneState& state, const TempDir& dir,
                    const NoiseModel* noise = nullptr, uint64_t key = 0, int step = 0) {
  Renderer r(scene.model);
  r.set_state(state);
  Images im;
  r.render(im.frame, true);
  im.obs = make_observation(scene.model, im.frame);
  if (noise) apply_observation_noise(im.obs, *noise, key, step);
  std::vector<uint8_t> rgb;
  colorize(scene.model, im.frame, rgb);
  const int W = im.frame.width, H = im.frame.height;
  write_depth_png(dir.file("depth.png"), im.obs.depth, W, H);
  write_png8(dir.file("rgb.png"), {W, H, 3, rgb});
  write_png8(dir.file("seg.png"), {W, H, 1, im.frame.seg});
  return im;
}

void write_setup(const Scene& scene, const TempDir& dir, double reveal = 0.9) {
  PlanSetup s = plan_setup_for_scene(scene);
  s.reveal = reveal;
  std::ofstream(dir.file("setup.json")) << plan_setup_to_json(s).dump(1);
}

std::string plan_args(const TempDir& dir, const std::string& policy, bool labels,
                      int target_label) {
  std::string a = "plan --setup '" + dir.file("setup.json") + "' --depth '" +
                  dir.file("depth.png") + "' --color '" + dir.file("rgb.png") + "' --policy " +
                  policy + " --state '" + dir.file("state.json") + "' --out '" + dir.file("out") +
                  "'";
  if (labels)
    a += " --labels '" + dir.file("seg.png") + "' --target-label " + std::to_string(target_label);
  return a;
}

Json run_plan_cli(const TempDir& dir, const std::string& args) {
  const CliResult r = cli(dir, args);
  INFO(r.err);
  REQUIRE(r.code == 0);
  return read_json_file(dir.file("out/plan.json"));
}

// the true object most pixels of mask `id` in out/labels.png show
int object_under_mask(const TempDir& dir, const Frame& frame, int id, int target) {
  const Image8 labels = read_png8(dir.file("out/labels.png"), 1);
  std::vector<int> count(256, 0);
  for (size_t p = 0; p < labels.data.size(); ++p)
    if (labels.data[p] == id) ++count[frame.seg[p]];
  int best = -1, most = 0;
  for (int s = kSegObjectBase; s < 256; ++s)
    if (s - kSegObjectBase != target && count[s] > most) {
      most = count[s];
      best = s - kSegObjectBase;
    }
  return best;
}

struct Step {
  int object = -1, side = 0;
  double distance = 0;
};
struct Drive {
  std::vector<Step> steps;
  std::string termination;
};

// a rollout whose decisions come from `laxray plan` calls on images written to disk
Drive drive_through_plan(const Scene& scene, const std::string& policy, bool labels,
                         const NoiseModel* noise = nullptr, uint64_t key = 0) {
  TempDir dir;
  write_setup(scene, dir, 1.0);
  SceneState state = scene.state;
  Drive d;
  d.termination = "budget";
  for (int step = 0;; ++step) {
    const Images im = write_images(scene, state, dir, noise, key, step);
    if (target_visible_fraction(scene.model, state, im.frame) >= 0.9) {
      d.termination = "revealed";
      break;
    }
    if (step >= 10) break;
    const Json plan =
        run_plan_cli(dir, plan_args(dir, policy, labels, seg_id_of_object(scene.model.target)));
    REQUIRE(plan["step"] == step);
    if (plan["status"] == "no_action") {
      d.termination = "no_action";
      break;
    }
    REQUIRE(plan["status"] == "push");
    const Json& push = plan["push"];
    Step s;
    const int id = push["mask_id"].get<int>();
    s.object = labels && !noise ? object_of_label(static_cast<uint8_t>(id))
                                : object_under_mask(dir, im.frame, id, scene.model.target);
    s.side = push["blade_side"] == "left" ? -1 : 1;
    s.distance = push["distance"].get<double>();
    if (s.object >= 0) push_lateral(scene.model, state, s.object, s.distance);
    d.steps.push_back(s);
  }
  return d;
}

using test::oracle_rollout;

void check_same_rollout(const RolloutResult& want, const Drive& got) {
  REQUIRE(got.steps.size() == want.steps.size());
  CHECK(got.termination == want.termination);
  for (size_t i = 0; i < want.steps.size(); ++i) {
    INFO("step " << i);
    CHECK(got.steps[i].object == want.steps[i].object);
    CHECK(got.steps[i].side == want.steps[i].action.side);
    // depth PNGs hold millimetres: the estimated boxes move by under a millimetre
    CHECK(std::abs(got.steps[i].distance - want.steps[i].action.distance) < 2e-3);
  }
}

const char* const kPolicies[] = {"scan", "gupta", "mdar", "dar", "der1"};

}  // namespace

TEST_CASE("plan: the same first push as the in-process rollout, with the engine's labels",
          "[plan]") {
  for (int seed = 0; seed < 4; ++seed) {
    const Scene scene = generated(4 + seed % 2 * 2, 100 + seed);
    TempDir dir;
    write_setup(scene, dir);
    write_images(scene, scene.state, dir);
    for (const char* policy : kPolicies) {
      INFO("scene seed " << 100 + seed << ", " << policy);
      fs::remove(dir.file("state.json"));
      const RolloutResult want = oracle_rollout(scene, policy);
      REQUIRE_FALSE(want.steps.empty());
      const Json plan =
          run_plan_cli(dir, plan_args(dir, policy, true, seg_id_of_object(scene.model.target)));
      REQUIRE(plan["status"] == "push");
      const PushAction& a = want.steps[0].action;
      CHECK(plan["push"]["mask_id"] == a.label);
      CHECK(plan["push"]["blade_side"] == (a.side < 0 ? "left" : "right"));
      CHECK(std::abs(plan["push"]["distance"].get<double>() - a.distance) < 2e-3);
      for (int k = 0; k < 3; ++k) {
        CHECK(std::abs(plan["push"]["q_shelf"][k].get<double>() - a.q_shelf[k]) < 2e-3);
        CHECK(std::abs(plan["push"]["q_camera"][k].get<double>() - a.q_camera[k]) < 2e-3);
      }
      CHECK(plan["distributions"]["p1d"].size() == 256);
      CHECK(fs::exists(dir.file("out/plan.png")));
      CHECK(read_json_file(dir.file("state.json"))["step"] == 1);
    }
  }
}

TEST_CASE("plan: whole rollouts driven through plan calls match the in-process rollout", "[plan]") {
  const std::pair<int, uint64_t> scenes[] = {{4, 7}, {6, 11}};
  for (const auto& [occluders, seed] : scenes) {
    const Scene scene = generated(occluders, seed);
    for (const char* policy : {"dar", "scan", "der1", "unveil"}) {
      INFO(occluders << " occluders, seed " << seed << ", " << policy);
      check_same_rollout(oracle_rollout(scene, policy), drive_through_plan(scene, policy, true));
    }
  }
}

TEST_CASE("plan: missing depth pixels take the same path as in the simulator", "[plan]") {
  // edge dropout written into the depth PNG (0 = missing) and given to the in-process rollout
  NoiseModel dropout;
  dropout.dropout_edge_probability = 0.5;
  dropout.dropout_probability = 0.01;
  const Scene scene = generated(4, 21);
  for (const char* policy : {"dar", "mdar"}) {
    INFO(policy);
    const RolloutResult want = oracle_rollout(scene, policy, &dropout, 5);
    check_same_rollout(want, drive_through_plan(scene, policy, true, &dropout, 5));
  }
  // the PNG really has missing pixels inside the shelf
  TempDir dir;
  write_images(scene, scene.state, dir, &dropout, 5, 0);
  int w, h, missing = 0;
  for (float d : read_depth_png(dir.file("depth.png"), w, h)) missing += d == 0;
  CHECK(missing > 500);
}

TEST_CASE("plan: the depth-edge and HSV segmentation", "[plan]") {
  // measured agreement with the engine's own segmentation on 12 generated scenes
  int objects = 0, matched = 0, target_exact = 0, first_same = 0, decisions = 0;
  for (int seed = 0; seed < 12; ++seed) {
    const Scene scene = generated(2 + seed % 4 * 2, 300 + seed);
    TempDir dir;
    write_setup(scene, dir);
    const Images im = write_images(scene, scene.state, dir);
    const Json plan = run_plan_cli(dir, plan_args(dir, "dar", false, -1));
    CHECK(plan["segmentation"] == "depth_edges");
    const Image8 labels = read_png8(dir.file("out/labels.png"), 1);
    const Image8 target = read_png8(dir.file("out/target_mask.png"), 1);
    bool exact = true;
    for (size_t p = 0; p < labels.data.size(); ++p)
      exact &= (target.data[p] != 0) == (im.obs.target_mask[p] != 0);
    target_exact += exact;
    // each visible occluder (>= 100 px) found as one mask with IoU >= 0.8
    for (size_t i = 0; i < scene.model.object_count(); ++i) {
      if (static_cast<int>(i) == scene.model.target) continue;
      const uint8_t id = seg_id_of_object(static_cast<int>(i));
      std::vector<int> inter(256, 0), size(256, 0);
      int area = 0;
      for (size_t p = 0; p < labels.data.size(); ++p) {
        size[labels.data[p]] += 1;
        if (im.frame.seg[p] == id) {
          ++area;
          inter[labels.data[p]] += 1;
        }
      }
      if (area < 100) continue;
      ++objects;
      double best = 0;
      for (int l = 1; l < 256; ++l)
        if (inter[l] > 0) best = std::max(best, double(inter[l]) / (area + size[l] - inter[l]));
      matched += best >= 0.8;
    }
    const RolloutResult want = oracle_rollout(scene, "dar", nullptr, 0);
    if (!want.steps.empty() && plan["status"] == "push") {
      ++decisions;
      const int obj =
          object_under_mask(dir, im.frame, plan["push"]["mask_id"].get<int>(), scene.model.target);
      first_same += obj == want.steps[0].object &&
                    (plan["push"]["blade_side"] == "left" ? -1 : 1) == want.steps[0].action.side;
    }
  }
  WARN("segmentation: " << matched << "/" << objects << " occluders matched (IoU >= 0.8), "
                        << target_exact << "/12 target masks exact, first DAR push the same on "
                        << first_same << "/" << decisions << " scenes");
  CHECK(target_exact == 12);
  CHECK(matched >= 0.85 * objects);
  CHECK(first_same >= decisions * 2 / 3);
}

TEST_CASE("plan: revealed and no-action are said plainly, exit 0", "[plan]") {
  {
    test::Builder b;  // the target in plain view
    b.target(0.0, 0.30);
    b.box(-0.20, -0.14, 0.10);
    TempDir dir;
    write_setup(b.scene, dir);
    write_images(b.scene, b.scene.state, dir);
    const CliResult r = cli(dir, plan_args(dir, "dar", true, seg_id_of_object(0)));
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK_THAT(r.out, Catch::Contains("target already revealed"));
    const Json plan = read_json_file(dir.file("out/plan.json"));
    CHECK(plan["status"] == "revealed");
    CHECK(plan["push"].is_null());
    CHECK(plan["target_visible_estimate"].get<double>() > 0.9);
    CHECK_FALSE(fs::exists(dir.file("state.json")));  // nothing decided, nothing to remember
  }
  {
    test::Builder b;  // five boxes wall to wall: no blade fits anywhere
    b.target(0.0, 0.45);
    for (int i = 0; i < 5; ++i) b.box(-0.245 + 0.098 * i, -0.245 + 0.098 * i + 0.097, 0.10);
    TempDir dir;
    write_setup(b.scene, dir);
    write_images(b.scene, b.scene.state, dir);
    const CliResult r = cli(dir, plan_args(dir, "der1", true, seg_id_of_object(0)));
    INFO(r.err);
    REQUIRE(r.code == 0);
    CHECK_THAT(r.out, Catch::Contains("no action possible"));
    CHECK(read_json_file(dir.file("out/plan.json"))["status"] == "no_action");
  }
}

TEST_CASE("plan: bad input is one line naming the file or field, and writes nothing", "[plan]") {
  const Scene scene = generated(4, 3);
  TempDir dir;
  write_setup(scene, dir);
  write_images(scene, scene.state, dir);
  auto fails = [&](const std::string& args, const std::string& part) {
    INFO(args);
    const CliResult r = cli(dir, args);
    INFO(r.err);
    CHECK(r.code == 1);
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK_THAT(r.err, Catch::Contains(part));
    CHECK_FALSE(fs::exists(dir.file("out")));
    CHECK_FALSE(fs::exists(dir.file("state.json")));
  };
  const std::string good = plan_args(dir, "dar", false, -1);
  auto with = [&](const std::string& from, const std::string& to) {
    std::string a = good;
    a.replace(a.find(from), from.size(), to);
    return a;
  };
  fails(with("depth.png", "nothere.png"), "nothere.png");
  fails(with("depth.png", "rgb.png"), "rgb.png");  // not a 16-bit grey depth image
  fails(with("depth.png", "seg.png"), "16-bit");
  fails(with("--policy dar", "--policy foo"), "unknown policy");
  std::ofstream(dir.file("small.json")) << [&] {
    Json j = plan_setup_to_json(plan_setup_for_scene(scene));
    j["camera"]["width"] = 128;
    return j.dump();
  }();
  fails(with("setup.json", "small.json"), "depth.png: image is 256x256 but the set-up's camera");
  std::ofstream(dir.file("bad.json")) << [&] {
    Json j = plan_setup_to_json(plan_setup_for_scene(scene));
    j["segmentation"]["edge_threshold"] = -1;
    return j.dump();
  }();
  fails(with("setup.json", "bad.json"), "bad.json.segmentation.edge_threshold");
  std::ofstream(dir.file("bad2.json")) << [&] {
    Json j = plan_setup_to_json(plan_setup_for_scene(scene));
    j.erase("target");
    return j.dump();
  }();
  fails(with("setup.json", "bad2.json"), "missing key");
  // reveal's range is the protocol's row, in the tables' one form
  std::ofstream(dir.file("bad3.json")) << [&] {
    Json j = plan_setup_to_json(plan_setup_for_scene(scene));
    j["reveal"] = 1.5;
    return j.dump();
  }();
  fails(with("setup.json", "bad3.json"), "bad3.json.reveal must be a number in (0, 1] (got 1.5)");
  // a state file of another policy
  {
    std::ofstream(dir.file("state.json")) << Json{
        {"format", kPlanStateFormat},
        {"policy", "scan"},
        {"setup_hash", "x"},
        {"step", 1},
        {"memory", Json::object()}}.dump();
    const CliResult r = cli(dir, good);
    CHECK(r.code == 1);
    CHECK_THAT(r.err, Catch::Contains("state of policy scan, not dar"));
    CHECK_FALSE(fs::exists(dir.file("out")));
    fs::remove(dir.file("state.json"));
  }
}

TEST_CASE("plan: a policy's memory survives the state file bit for bit", "[plan]") {
  const Scene scene = generated(6, 42);
  for (const char* name : {"scan", "dar", "der1", "unveil", "belief"}) {
    INFO(name);
    OraclePerception perception(PoseGrid{}, OccupancyOptions{}, test::shared_cache());
    std::unique_ptr<Policy> kept = make_policy(name, perception);
    SceneState state = scene.state;
    Renderer r(scene.model);
    for (int step = 0; step < 4; ++step) {
      r.set_state(state);
      Frame f;
      r.render(f);
      const Observation obs = make_observation(scene.model, f);
      // a new process: a fresh policy restored from the state file's JSON text
      OraclePerception other(PoseGrid{}, OccupancyOptions{}, test::shared_cache());
      std::unique_ptr<Policy> restored = make_policy(name, other);
      const Json text = Json::parse(policy_state_to_json(kept->save_state()).dump());
      restored->restore_state(policy_state_from_json(text, "state"), "state");
      const Decision da = kept->decide(obs), db = restored->decide(obs);
      CHECK(kept->save_state() == restored->save_state());
      CHECK(da.history_after == db.history_after);
      REQUIRE(da.has_action == db.has_action);
      if (!da.has_action) break;
      CHECK(da.action.label == db.action.label);
      CHECK(da.action.distance == db.action.distance);
      push_lateral(scene.model, state, object_of_label(da.action.label), da.action.distance);
    }
    // reset() is a fresh search: the state of a policy that never decided
    kept->reset();
    CHECK(kept->save_state() == make_policy(name, perception)->save_state());
  }
}

TEST_CASE("plan: a bad policy state names its key", "[plan]") {
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, test::shared_cache());
  const PolicyState good = make_policy("scan", perception)->save_state();
  auto fails = [&](const char* policy, PolicyState s, const char* what) {
    INFO(policy << ": " << what);
    CHECK_THROWS_WITH(make_policy(policy, perception)->restore_state(s, "s.memory"),
                      Catch::Contains(what));
  };
  PolicyState s = good;
  s["history"] = {1, -2};
  fails("scan", s, "s.memory.history[1]");
  s = good;
  s.erase("scan_direction");
  fails("scan", s, "missing key \"scan_direction\"");
  fails("dar", good, "unknown key \"scan_direction\" for policy dar");
  s = good;
  s["futile"] = {3, 2, 0, 1};
  fails("scan", s, "s.memory.futile[0].side");
  s = good;
  s["pose_count"] = {4};
  s["poses"] = {4};
  fails("scan", s, "s.memory.poses[0]");
  CHECK_THROWS_WITH(policy_state_from_json(Json{{"history", "x"}}, "s.memory"),
                    Catch::Contains("s.memory.history must be an array of numbers"));
}
