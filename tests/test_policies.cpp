// Policies on hand-built scenes: DAR's clear first push, never covering a partly seen target,
// M-DAR's back-and-forth against DAR's history, DER-1 against DAR, make_policy's names, and the
// observation boundary through depth PNGs.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/engine/scene.hpp"
#include "laxray/io/image_io.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/perception/predict.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/policies/policy_common.hpp"
#include "tests/hand_scenes.hpp"

using namespace laxray;

namespace {

using test::Builder;
using test::shared_cache;

using test::observe;

double visible(const Scene& scene) {
  Renderer r(scene.model);
  r.set_state(scene.state);
  Frame f;
  r.render(f);
  return target_visible_fraction(scene.model, scene.state, f);
}

struct Run {
  OraclePerception perception{PoseGrid{}, OccupancyOptions{}, shared_cache()};
  std::unique_ptr<Policy> policy;
  explicit Run(const std::string& name, const PolicyOptions& options = {})
      : policy(make_policy(name, perception, options)) {}
  RolloutResult rollout(const Scene& s, int max_actions = 10) {
    RolloutConfig c;
    c.max_actions = max_actions;
    return run_rollout(s, *policy, c);
  }
};

// does an action push the object with this simulator index?
bool pushes(const PushAction& a, int object) {
  return object_of_label(a.label) == object;
}

// DER-1's predicted entropy of every candidate (the paper's, as DER-1 computes it) and DAR's area
// reduction
struct Scored {
  PushAction action;
  double area = 0, entropy = 0;
};
std::vector<Scored> score_candidates(const Observation& obs, Perception& perception) {
  const Decision d = make_policy("dar", perception)->decide(obs);
  const SceneEstimate est = estimate_objects(obs);
  const std::vector<float> empty = empty_shelf_depth(obs.camera, obs.shelf);
  std::vector<Scored> out;
  for (const PushAction& a : candidate_pushes(obs, est)) {
    const Observation next = predict_after_push(obs, empty, a);
    const std::vector<double> h =
        history_min(d.history_after, perception.predict(next, PredictMode::kHypothetical).p1d);
    out.push_back({a, area_reduction(*est.find(a.label), a, d.history_after), paper_entropy(h)});
  }
  return out;
}

bool same_action(const PushAction& a, const PushAction& b) {
  return a.label == b.label && a.side == b.side;
}

}  // namespace

// the target right behind one wide box near the middle; a second box close on one side leaves
// the wide box room to move only the other way: DAR pushes the wide box that way and reveals
TEST_CASE("dar: the clear first push, both ways", "[policies]") {
  for (int sign : {+1, -1}) {
    INFO("free side " << sign);
    Builder b;
    b.target(0.0, 0.40);
    const int wide = b.box(-0.07, 0.07, 0.10);
    // 15 mm from the wide box: less than a blade plus the 1 cm minimum push
    if (sign > 0)
      b.box(-0.20, -0.085, 0.10);
    else
      b.box(0.085, 0.20, 0.10);
    validate_scene(b.scene);
    REQUIRE(visible(b.scene) < 0.05);
    Run run("dar");
    const Decision d = run.policy->decide(observe(b.scene));
    REQUIRE(d.has_action);
    CHECK(pushes(d.action, wide));
    CHECK(d.action.distance * sign > 0.1);
    CHECK(d.score > 0);
    const RolloutResult r = run.rollout(b.scene);
    REQUIRE(r.steps.size() == 1);
    CHECK(r.steps[0].object == wide);
    CHECK(r.steps[0].actual_distance * sign > 0.1);
    CHECK(r.termination == "revealed");
  }
}

// the target peeks out to the right of a wide box A that touches the left wall (A cannot be
// pushed); box E to the right can go right a little or left a long way, over the seen part of
// the target. DAR and Gupta must not take E's push left.
TEST_CASE("dar, gupta: never cover a partly revealed target more", "[policies]") {
  Builder b;
  b.target(-0.10, 0.40);
  b.box(-0.245, -0.066, 0.10);
  const int e = b.box(0.125, 0.205, 0.10, 0.05);
  validate_scene(b.scene);
  const double seen = visible(b.scene);
  REQUIRE(seen > 0.2);
  REQUIRE(seen < 0.9);
  const Observation obs = observe(b.scene);
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  // the covering push exists: E to the left, past the target's seen columns
  const SceneEstimate est = estimate_objects(obs);
  REQUIRE(est.target_seen);
  PushAction cover;
  bool has_cover = false;
  for (const PushAction& a : candidate_pushes(obs, est))
    if (pushes(a, e) && a.distance < -0.1) {
      cover = a;
      has_cover = true;
    }
  REQUIRE(has_cover);
  for (const char* name : {"dar", "gupta"}) {
    INFO(name);
    const Decision d = make_policy(name, perception)->decide(obs);
    REQUIRE(d.has_action);
    CHECK_FALSE(same_action(d.action, cover));
    CHECK(pushes(d.action, e));
    CHECK(d.action.distance > 0);
    if (std::string(name) == "gupta") {
      // Gupta's occupancy has no mass on the seen target's columns: by its score alone the
      // covering push would win, so the exclusion is what keeps it from being chosen
      CHECK(area_reduction(*est.find(cover.label), cover, d.history_after) > d.score + 1e-6);
    }
  }
}

// A (0.10 wide) and C (0.07 wide, the target behind it) in the front row. Both push A right
// first (more mass behind it), into columns seen empty at t = 0. M-DAR, without history, then
// sees the target's mass behind A's new place and pushes A straight back; DAR's P'_t remembers
// those columns were empty and pushes C, which reveals the target. With the blade margin (our
// earlier rule): pushed to contact (the paper's), A ends against C and no candidate is left.
TEST_CASE("mdar undoes its push where dar's history does not", "[policies]") {
  PolicyOptions margin;
  margin.candidates.blade_margin = true;
  Builder b;
  b.target(0.12, 0.42);
  const int a = b.box(-0.17, -0.07, 0.10);
  const int c = b.box(0.04, 0.11, 0.10);
  validate_scene(b.scene);
  REQUIRE(visible(b.scene) < 0.05);
  const RolloutResult mdar = Run("mdar", margin).rollout(b.scene);
  const RolloutResult dar = Run("dar", margin).rollout(b.scene);
  // the same first push
  REQUIRE(mdar.steps.size() >= 2);
  REQUIRE(dar.steps.size() >= 2);
  CHECK(mdar.steps[0].object == a);
  CHECK(dar.steps[0].object == a);
  CHECK(mdar.steps[0].action.distance > 0);
  CHECK(dar.steps[0].action.distance > 0);
  // M-DAR: A again, the other way; DAR: C
  CHECK(mdar.steps[1].object == a);
  CHECK(mdar.steps[1].action.distance < 0);
  CHECK(dar.steps[1].object == c);
  // no DAR push undoes the one before it
  for (size_t i = 1; i < dar.steps.size(); ++i)
    CHECK_FALSE((dar.steps[i].object == dar.steps[i - 1].object &&
                 dar.steps[i].action.distance * dar.steps[i - 1].action.distance < 0));
  CHECK(dar.success);
  CHECK(dar.steps.size() < mdar.steps.size());
  // to contact, the same first push leaves A touching C: no blade fits between them and
  // neither can move further the other way, so both policies end with no candidate
  for (const char* name : {"mdar", "dar"}) {
    const RolloutResult r = Run(name).rollout(b.scene);
    REQUIRE(r.steps.size() == 1);
    CHECK(r.steps[0].object == a);
    CHECK(r.termination == "no_action");
  }
}

// the target behind a far box, with a near box on each side: several candidate pushes
static Builder three_box_scene(double far_box_x0 = 0.0, double target_x = 0.05) {
  Builder b;
  b.target(target_x, 0.45);
  b.box(-0.17, -0.07, 0.10);
  b.box(far_box_x0, far_box_x0 + 0.10, 0.28, 0.06);
  b.box(0.12, 0.19, 0.10);
  validate_scene(b.scene);
  return b;
}

// DER-1 and DAR by their definitions: DAR takes the push with the largest area reduction,
// DER-1 the one with the lowest predicted (paper's, unnormalised) entropy; here those are
// different pushes (with the far box and the target moved right; among the scenes of that
// family this one separates them most clearly)
TEST_CASE("der1 and dar choose differently by their definitions", "[policies]") {
  Builder b = three_box_scene(0.02, 0.08);
  REQUIRE(visible(b.scene) < 0.05);
  const Observation obs = observe(b.scene);
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  const std::vector<Scored> scored = score_candidates(obs, perception);
  REQUIRE(scored.size() >= 2);
  size_t best_area = 0, best_entropy = 0;
  for (size_t i = 1; i < scored.size(); ++i) {
    if (scored[i].area > scored[best_area].area + 1e-12) best_area = i;
    if (scored[i].entropy < scored[best_entropy].entropy - 1e-9) best_entropy = i;
  }
  REQUIRE(best_area != best_entropy);
  // not a near tie: the two criteria really disagree
  CHECK(scored[best_area].entropy > scored[best_entropy].entropy + 1e-3);
  CHECK(scored[best_entropy].area < scored[best_area].area - 0.005);
  const Decision dar = make_policy("dar", perception)->decide(obs);
  const Decision der = make_policy("der1", perception)->decide(obs);
  REQUIRE(dar.has_action);
  REQUIRE(der.has_action);
  CHECK(same_action(dar.action, scored[best_area].action));
  CHECK(same_action(der.action, scored[best_entropy].action));
  CHECK_FALSE(same_action(dar.action, der.action));
  CHECK(der.score == Approx(scored[best_entropy].entropy).margin(1e-12));
}

TEST_CASE("make_policy: names", "[policies]") {
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  for (const char* name :
       {"scan", "gupta", "mdar", "dar", "der1", "der2", "der3", "der7", "unveil"})
    CHECK(make_policy(name, perception)->name() == name);
  PolicyOptions two;
  two.horizon = 2;
  CHECK(make_policy("der", perception, two)->name() == "der2");
  CHECK(canonical_policy_name("der", 2) == "der2");
  CHECK(canonical_policy_name("dar", 2) == "dar");
  CHECK(make_policy("der", perception)->name() == "der1");  // default horizon
  for (const char* bad : {"nope", "der0", "DAR", "der-1", "derx", ""}) {
    INFO("name \"" << bad << "\"");
    try {
      make_policy(bad, perception);
      FAIL("accepted");
    } catch (const Error& e) {
      CHECK(std::string(e.what()).find("\"" + std::string(bad) + "\"") != std::string::npos);
    }
  }
  PolicyOptions zero;
  zero.horizon = 0;
  CHECK_THROWS_AS(make_policy("der", perception, zero), Error);
}

// the observation boundary at run time: a decision from a rendered frame equals the decision on
// the same observation after its depth went through a 16-bit millimetre PNG
TEST_CASE("policies decide the same after a depth PNG round trip", "[policies]") {
  Builder b = three_box_scene();
  const Observation obs = observe(b.scene);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("laxray_policy_depth_" + std::to_string(::getpid()) + ".png"))
                               .string();
  write_depth_png(path, obs.depth, obs.width(), obs.height());
  int w = 0, h = 0;
  Observation png = obs;
  png.depth = read_depth_png(path, w, h);
  std::filesystem::remove(path);
  REQUIRE(w == obs.width());
  REQUIRE(h == obs.height());
  REQUIRE(png.depth != obs.depth);  // quantised to millimetres
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  for (const char* name : {"scan", "gupta", "mdar", "dar", "der1", "der2"}) {
    INFO(name);
    const Decision d1 = make_policy(name, perception)->decide(obs);
    const Decision d2 = make_policy(name, perception)->decide(png);
    REQUIRE(d1.has_action);
    REQUIRE(d2.has_action);
    CHECK(same_action(d1.action, d2.action));
    CHECK(d1.action.distance == Approx(d2.action.distance).margin(2e-3));
    CHECK(d1.candidates == d2.candidates);
  }
}

// §IV-B: a candidate's distance is "the distance the object can be pushed until it collides
// either with another object or the shelf" (the default); our earlier rule stops one blade
// thickness short. The two differ by exactly the blade thickness, push for push.
TEST_CASE("candidates: pushes run to contact, blade_margin stops one blade short", "[policies]") {
  Builder b;
  b.target(0.0, 0.45);
  b.box(-0.06, 0.02, 0.15);
  b.box(0.08, 0.14, 0.12);
  const Observation obs = observe(b.scene);
  const SceneEstimate est = estimate_objects(obs);
  CandidateOptions paper;
  CHECK_FALSE(paper.blade_margin);
  CHECK_FALSE(paper.futile_memory);
  CandidateOptions ours;
  ours.blade_margin = true;
  const std::vector<PushAction> to_contact = candidate_pushes(obs, est, paper);
  const std::vector<PushAction> short_of = candidate_pushes(obs, est, ours);
  REQUIRE(to_contact.size() >= 2);
  int matched = 0;
  for (const PushAction& a : to_contact)
    for (const PushAction& c : short_of)
      if (same_action(a, c)) {
        ++matched;
        CHECK(std::abs(a.distance) - std::abs(c.distance) ==
              Approx(obs.blade_thickness).margin(1e-12));
        CHECK((a.distance > 0) == (c.distance > 0));
      }
  CHECK(matched == static_cast<int>(short_of.size()));
}

// the futile-push memory (our earlier rule) drops a push whose object did not move; without it
// (the paper's) the same push stays a candidate
TEST_CASE("candidates: only futile_memory drops a push that moved nothing", "[policies]") {
  Builder b;
  b.target(0.0, 0.45);
  b.box(-0.06, 0.02, 0.15);
  const Observation obs = observe(b.scene);
  for (bool memory : {false, true}) {
    PolicyOptions po;
    po.candidates.futile_memory = memory;
    SearchMemory m;
    const CandidateSet first = policy_candidates(obs, m, po.candidates);
    REQUIRE_FALSE(first.pushes.empty());
    // the last push "moved nothing": the same observation comes back
    m.has_last = true;
    m.last.label = first.pushes[0].label;
    m.last.side = first.pushes[0].side;
    const ObjectEstimate* o = first.estimate.find(first.pushes[0].label);
    REQUIRE(o != nullptr);
    m.last.u_min = o->u_min;
    m.last.u_max = o->u_max;
    const CandidateSet again = policy_candidates(obs, m, po.candidates);
    bool offered = false;
    for (const PushAction& a : again.pushes) offered |= same_action(a, first.pushes[0]);
    CHECK(offered == !memory);
  }
}

// Gupta-2013's two readings (policies/policy_gupta.hpp): both put mass only in occluder columns and
// sum to 1; the hidden-depth reading weighs a column by the depth hidden behind its occluder, so a
// box near the back wall counts for much less than the same box near the front, more so than its
// smaller image does under the pixel reading
TEST_CASE("gupta: pixel and hidden-depth occupancies", "[policies]") {
  Builder b;
  b.target(0.0, 0.50);
  b.box(-0.20, -0.12, 0.10);  // near the front
  b.box(0.10, 0.18, 0.46);    // near the back wall
  const Observation obs = observe(b.scene);
  const std::vector<float> empty = empty_shelf_depth(obs.camera, obs.shelf);
  GuptaOptions pixels, hidden;
  hidden.occupancy = "hidden_depth";
  const std::vector<double> p = gupta_occupancy(obs, pixels, empty);
  const std::vector<double> h = gupta_occupancy(obs, hidden, empty);
  const SceneEstimate est = estimate_objects(obs);
  REQUIRE(est.objects.size() == 2);
  double sum_p = 0, sum_h = 0;
  std::vector<double> mass_p(2, 0), mass_h(2, 0);
  for (int u = 0; u < obs.width(); ++u) {
    sum_p += p[static_cast<size_t>(u)];
    sum_h += h[static_cast<size_t>(u)];
    bool occluder = false;
    for (size_t k = 0; k < 2; ++k)
      if (est.objects[k].columns[static_cast<size_t>(u)]) {
        occluder = true;
        mass_p[k] += p[static_cast<size_t>(u)];
        mass_h[k] += h[static_cast<size_t>(u)];
      }
    if (!occluder) {
      CHECK(p[static_cast<size_t>(u)] == 0);
      CHECK(h[static_cast<size_t>(u)] == 0);
    }
  }
  CHECK(sum_p == Approx(1.0));
  CHECK(sum_h == Approx(1.0));
  // objects[0] is the front box (lower label, placed first)
  const size_t front = est.objects[0].x_min < 0 ? 0 : 1, back = 1 - front;
  CHECK(mass_p[front] > mass_p[back]);
  CHECK(mass_h[front] / mass_h[back] > 1.3 * mass_p[front] / mass_p[back]);
  // the policy reads the option
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  PolicyOptions po;
  po.gupta = hidden;
  const Decision d = make_policy("gupta", perception, po)->decide(obs);
  CHECK(d.p1d == h);
}
