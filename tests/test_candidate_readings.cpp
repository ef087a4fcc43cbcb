// The readings of §IV-B's candidate rules beyond our default (CandidateOptions): push distances
// from the image (distance = masks) and the blade slot's depth and width, each on a hand-made
// scene whose answer follows from its geometry; and the history readings (HistoryOptions) on a
// hand-computed pair of steps.
#include <catch2/catch.hpp>
#include <cmath>
#include <optional>

#include "hand_scenes.hpp"
#include "laxray/bench/bench_config.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/policies/history.hpp"
#include "laxray/policies/search_memory.hpp"

using namespace laxray;
using namespace laxray::test;

namespace {

// the candidate of `label` with the blade on `side`, or null
const PushAction* find(const std::vector<PushAction>& c, uint8_t label, int side) {
  for (const PushAction& a : c)
    if (a.label == label && a.side == side) return &a;
  return nullptr;
}

uint8_t label_of(const SceneEstimate& est, double x) {
  for (const ObjectEstimate& o : est.objects)
    if (o.x_min <= x && x <= o.x_max) return o.label;
  return kNoObject;
}

}  // namespace

TEST_CASE("candidate readings: distance from the masks stops at a seen object behind",
          "[policies]") {
  // A box in front (x in [-0.15, -0.05], z 0.12) and one far behind it to the right (x from
  // 0.05, z 0.42): their depth ranges are apart, so the 3-D boxes leave A the whole way to the
  // right wall; in the image B's mask lies beyond A's in the same rows, so the mask reading
  // stops A where B's edge appears on A's front plane: short of the wall, and short of B's
  // true x (a point behind, seen at the same column, lies nearer the axis at A's depth)
  Builder b;
  b.target(-0.18, 0.45);
  b.box(-0.15, -0.05, 0.12);
  b.box(0.05, 0.12, 0.42);
  const Observation obs = observe(b.scene);
  const SceneEstimate est = estimate_objects(obs);
  const uint8_t a = label_of(est, -0.10);
  REQUIRE(a != kNoObject);
  const ObjectEstimate& ea = *est.find(a);
  CandidateOptions boxes, masks;
  masks.distance = CandidateOptions::Distance::kMasks;
  const std::vector<PushAction> bc = candidate_pushes(obs, est, boxes);
  const std::vector<PushAction> mc = candidate_pushes(obs, est, masks);
  const PushAction* by_boxes = find(bc, a, -1);
  const PushAction* by_masks = find(mc, a, -1);
  REQUIRE(by_boxes);
  REQUIRE(by_masks);
  CHECK(by_boxes->distance == Approx(0.25 - ea.x_max).margin(1e-9));  // to the wall
  CHECK(by_masks->distance > 0.01);
  CHECK(by_masks->distance < by_boxes->distance - 0.02);
  // B's seen edge (x 0.05 at depth 0.42 - 0.03) projected onto A's front plane, by hand
  const PinholeCamera cam(obs.camera);
  double p[3] = {0.05, 0.05, 0.39}, u, v;
  REQUIRE(cam.project(p, u, v));
  double d[3];
  cam.ray_direction(u - 0.5, v, d);
  const double t = (ea.z_front - cam.origin[2]) / d[2];
  const double x_at_front = cam.origin[0] + t * d[0];
  CHECK(by_masks->distance == Approx(x_at_front - ea.x_max).margin(0.004));
  // with nothing beyond it, the two readings agree: B pushed right runs to the wall either way
  const uint8_t bl = label_of(est, 0.08);
  const PushAction* b_boxes = find(bc, bl, -1);
  const PushAction* b_masks = find(mc, bl, -1);
  REQUIRE(b_boxes);
  REQUIRE(b_masks);
  CHECK(b_masks->distance == Approx(b_boxes->distance).margin(1e-9));
}

TEST_CASE("candidate readings: the blade slot's depth and width", "[policies]") {
  // A at x [0.00, 0.08] with its seen front at z 0.27 (its estimated box reaches back 0.08, so
  // its mid-depth is 0.31); B beside it on the left, 5 mm away, its front at z 0.29: the
  // blade's slot on A's left (10 mm) overlaps B in x; to A's front (z <= 0.27) it passes in
  // front of B, to A's mid-depth or back it meets B
  const auto run = [](double gap, const CandidateOptions& o, int side) {
    Builder b;
    b.target(0.18, 0.45);
    b.box(0.00, 0.08, 0.30);
    b.box(-0.08 - gap, -gap, 0.32);
    const Observation obs = observe(b.scene);
    const SceneEstimate est = estimate_objects(obs);
    const uint8_t a = label_of(est, 0.04);
    const ObjectEstimate& ea = *est.find(a);
    const ObjectEstimate& eb = *est.find(label_of(est, -0.04 - gap));
    REQUIRE(ea.z_front < eb.z_front);
    REQUIRE(eb.z_front < ea.mid_depth());
    const std::vector<PushAction> c = candidate_pushes(obs, est, o);
    const PushAction* p = find(c, a, side);
    return p ? std::optional<double>(p->distance) : std::nullopt;
  };
  CandidateOptions o;
  for (auto [depth, free] : {std::pair{CandidateOptions::SlotDepth::kFront, true},
                             std::pair{CandidateOptions::SlotDepth::kMid, false},
                             std::pair{CandidateOptions::SlotDepth::kBack, false}}) {
    o.slot_depth = depth;
    INFO("slot depth " << static_cast<int>(depth));
    CHECK(run(0.005, o, -1).has_value() == free);
  }
  // the slot's width: 15 mm from B, a slot of one blade (10 mm) fits, two (20 mm) meet B
  o = {};
  CHECK(run(0.015, o, -1).has_value());
  o.slot_width = 2;
  CHECK_FALSE(run(0.015, o, -1).has_value());
  // the blade on A's right: nothing there, so a 4-blade slot to its back still fits, and the
  // push (left, up to B) is the default's
  o.slot_width = 4;
  o.slot_depth = CandidateOptions::SlotDepth::kBack;
  const std::optional<double> right = run(0.015, o, +1), plain = run(0.015, {}, +1);
  REQUIRE(right.has_value());
  REQUIRE(plain.has_value());
  CHECK(*right == *plain);
}

TEST_CASE("history readings: the minimum over P_t, renormalised, or over pose counts",
          "[history][readings]") {
  // two observations of a 3-column P(x): 4 poses spread evenly, then 2 of them ruled out
  auto step = [](const std::vector<double>& p1d, int poses) {
    Decision d;
    d.p1d = p1d;
    d.distribution_poses = poses;
    d.consistent_poses = poses;
    return d;
  };
  const std::vector<double> first = {0.25, 0.5, 0.25}, second = {0.5, 0.5, 0.0};
  SearchMemory plain, renorm, counts;
  HistoryOptions h_plain, h_renorm, h_counts;
  h_renorm.renormalise = true;
  h_counts.values = HistoryOptions::Values::kPoseCounts;
  Decision a = step(first, 4), b = step(first, 4), c = step(first, 4);
  record_history(a, plain, true, h_plain);
  record_history(b, renorm, true, h_renorm);
  record_history(c, counts, true, h_counts);
  // the first step is P_t itself under every reading
  CHECK(a.history_after == first);
  CHECK(b.history_after == first);
  CHECK(c.history_after == first);
  a = step(second, 2), b = step(second, 2), c = step(second, 2);
  record_history(a, plain, true, h_plain);
  record_history(b, renorm, true, h_renorm);
  record_history(c, counts, true, h_counts);
  // the default: min(0.5, 0.25), min(0.5, 0.5), min(0, 0.25)
  CHECK(a.history_after == std::vector<double>{0.25, 0.5, 0.0});
  // renormalised: the same divided by 0.75
  CHECK(b.history_after[0] == Approx(1.0 / 3));
  CHECK(b.history_after[1] == Approx(2.0 / 3));
  CHECK(b.history_after[2] == 0.0);
  // pose counts: min(0.5 * 2, 0.25 * 4) = 1, min(1, 2) = 1, min(0, 1) = 0 poses, then over the
  // 2 poses of now: column 0 does not keep its old, smaller share
  CHECK(c.history_after == std::vector<double>{0.5, 0.5, 0.0});
  CHECK(counts.history == std::vector<double>{1.0, 1.0, 0.0});
  // a perception without poses cannot give counts
  Decision fcn = step(second, 0);
  CHECK_THROWS_WITH(record_history(fcn, counts, true, h_counts),
                    Catch::Contains("history.values = pose_counts"));
  // and the bench refuses the combination up front
  BenchConfig bc;
  bc.policy.history.values = HistoryOptions::Values::kPoseCounts;
  bc.perception = "fcn";
  CHECK_THROWS_WITH(finalize_bench_config(bc), Catch::Contains("history.values \"pose_counts\""));
}
