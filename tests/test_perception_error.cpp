// Controlled perception errors (perception/perception_error.hpp): each kind's rule on hand-made
// distributions, the keying of persistent and per-observation errors, the wrapper's IoU, and
// the bench section (checks, thread independence, the recorded IoU).
#include <algorithm>
#include <catch2/catch.hpp>
#include <numeric>

#include "hand_scenes.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/perception/perception_error.hpp"

using namespace laxray;

namespace {

using Kind = PerceptionErrorOptions::Kind;

PerceptionErrorOptions error(Kind kind, double strength, int band = 8) {
  PerceptionErrorOptions o;
  o.kind = kind;
  o.strength = strength;
  o.band = band;
  return o;
}

// a W x H distribution with all its mass at the given pixels, equally
Occupancy mass_at(int W, int H, const std::vector<std::pair<int, int>>& pixels) {
  Occupancy occ;
  occ.width = W;
  occ.height = H;
  occ.p2d.assign(static_cast<size_t>(W) * H, 0.0);
  for (auto [u, v] : pixels)
    occ.p2d[static_cast<size_t>(v) * W + u] = 1.0 / static_cast<double>(pixels.size());
  occ.p1d = collapse_columns(occ.p2d, W, H);
  occ.consistent.assign(10, 1);
  occ.consistent_poses = 10;
  return occ;
}

double sum(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0);
}

// a hand scene: one box in front of the target's possible places, the rest of the shelf open
Observation hand_observation() {
  test::Builder b;
  b.box(-0.05, 0.05, 0.15);
  b.target(0.0, 0.40);
  return test::observe(b.scene);
}

}  // namespace

TEST_CASE("perception_error: blur spreads each row's mass along x only", "[perception_error]") {
  Observation obs;  // blur reads no image
  Occupancy occ = mass_at(40, 5, {{20, 2}});
  degrade_occupancy(occ, obs, error(Kind::kBlur, 2.0), 1);
  CHECK(sum(occ.p2d) == Approx(1.0));
  // symmetric about the pixel, falling off like a Gaussian of sigma 2: exp(-1/8) from 1 to 0 px
  const auto at = [&](int u, int v) { return occ.p2d[static_cast<size_t>(v) * 40 + u]; };
  CHECK(at(19, 2) == Approx(at(21, 2)));
  CHECK(at(19, 2) / at(20, 2) == Approx(std::exp(-1.0 / 8)));
  CHECK(at(26, 2) > 0);   // 3 sigma reach
  CHECK(at(27, 2) == 0);  // beyond it
  for (int u = 0; u < 40; ++u) CHECK(at(u, 1) + at(u, 3) == 0);
  // P(x), the entropy and the pose flags follow the image: no poses are claimed any more
  CHECK(occ.p1d == collapse_columns(occ.p2d, 40, 5));
  CHECK(occ.entropy == Approx(entropy(occ.p1d)));
  CHECK(occ.consistent.empty());
  CHECK(occ.consistent_poses == 0);
  // at the border no mass is lost either
  Occupancy edge = mass_at(40, 5, {{0, 0}});
  degrade_occupancy(edge, obs, error(Kind::kBlur, 3.0), 1);
  CHECK(sum(edge.p2d) == Approx(1.0));
}

TEST_CASE("perception_error: missed mass drops whole bands of columns", "[perception_error]") {
  Observation obs;
  // mass in bands 0 (columns 0-7), 2 (16-23) and 4 (32-39), twice as much in band 2
  Occupancy base = mass_at(40, 4, {{1, 0}, {17, 1}, {18, 2}, {33, 3}});
  Occupancy none = base;
  degrade_occupancy(none, obs, error(Kind::kMissed, 0.0), 3);
  CHECK(none.p2d == base.p2d);
  // every band drawn to lose its mass: the heaviest keeps it, renormalised to 1
  Occupancy all = base;
  degrade_occupancy(all, obs, error(Kind::kMissed, 1.0), 3);
  CHECK(sum(all.p2d) == Approx(1.0));
  CHECK(all.p2d[1 * 40 + 17] == Approx(0.5));
  CHECK(all.p2d[2 * 40 + 18] == Approx(0.5));
  CHECK(all.p2d[0 * 40 + 1] == 0);
  // half the bands: what is left is the base's mass in the kept bands, rescaled
  for (uint64_t key = 0; key < 20; ++key) {
    Occupancy half = base;
    degrade_occupancy(half, obs, error(Kind::kMissed, 0.5), key);
    CHECK(sum(half.p2d) == Approx(1.0));
    double kept = 0;
    for (size_t i = 0; i < base.p2d.size(); ++i)
      if (half.p2d[i] > 0) kept += base.p2d[i];
    for (size_t i = 0; i < base.p2d.size(); ++i)
      if (half.p2d[i] > 0) CHECK(half.p2d[i] == Approx(base.p2d[i] / kept));
  }
  // an all-zero distribution (a prediction that sees the target everywhere) stays zero
  Occupancy zero = mass_at(40, 4, {});
  zero.p2d.assign(160, 0.0);
  degrade_occupancy(zero, obs, error(Kind::kMissed, 1.0), 3);
  CHECK(sum(zero.p2d) == 0);
}

TEST_CASE("perception_error: spurious mass lands only where nothing can hide",
          "[perception_error]") {
  const Observation obs = hand_observation();
  OraclePerception oracle(PoseGrid{}, OccupancyOptions{}, test::shared_cache());
  const Occupancy clean = oracle.predict(obs);
  const std::vector<float> empty = empty_shelf_depth(obs.camera, obs.shelf);
  int moved = 0;
  for (uint64_t key = 0; key < 8; ++key) {
    Occupancy occ = clean;
    degrade_occupancy(occ, obs, error(Kind::kSpurious, 0.25, 16), key);
    CHECK(sum(occ.p2d) == Approx(1.0));
    double spurious = 0;
    for (size_t i = 0; i < occ.p2d.size(); ++i) {
      if (occ.p2d[i] <= clean.p2d[i] * 0.75 * (1 + 1e-12)) continue;
      // a pixel that gained mass shows the empty shelf, no object, no target
      CHECK(obs.labels[i] == kNoObject);
      CHECK(obs.target_mask[i] == 0);
      CHECK(obs.depth[i] >= empty[i] - 0.005f);
      spurious += occ.p2d[i] - clean.p2d[i] * 0.75;
    }
    // when some square met open shelf, exactly the share 0.25 went there
    if (spurious > 0) {
      CHECK(spurious == Approx(0.25));
      ++moved;
    }
  }
  CHECK(moved > 0);
}

TEST_CASE("perception_error: persistent errors repeat, per-observation ones do not",
          "[perception_error]") {
  // two different observations of one rollout: a persistent pattern drops the same bands in
  // both; drawn per observation, the bands differ for some rollout key
  test::Builder b;
  b.box(-0.20, -0.12, 0.12);
  b.box(0.02, 0.12, 0.14);
  b.target(0.06, 0.40);
  Observation first = test::observe(b.scene);
  b.scene.state.x[0] += 0.03;
  Observation second = test::observe(b.scene);
  OraclePerception oracle(PoseGrid{}, OccupancyOptions{}, test::shared_cache());
  const auto dropped = [&](const Occupancy& clean, const Occupancy& occ) {
    std::vector<int> out;  // bands with clean mass and none left
    for (int band = 0; band * 4 < clean.width; ++band) {
      double c = 0, d = 0;
      for (int u = band * 4; u < std::min(clean.width, band * 4 + 4); ++u) {
        c += clean.p1d[static_cast<size_t>(u)];
        d += occ.p1d[static_cast<size_t>(u)];
      }
      if (c > 0 && d == 0) out.push_back(band);
    }
    return out;
  };
  int differ = 0;
  for (uint64_t rollout = 0; rollout < 6; ++rollout)
    for (bool persistent : {true, false}) {
      PerceptionErrorOptions o = error(Kind::kMissed, 0.5, 4);
      o.persistent = persistent;
      PerceptionWithErrors p(oracle, o, rollout);
      const Occupancy c1 = oracle.predict(first), c2 = oracle.predict(second);
      const Occupancy d1 = p.predict(first), d2 = p.predict(second);
      // the clean distributions share bands with mass; compare the drops on those
      std::vector<int> a = dropped(c1, d1), b2 = dropped(c2, d2), shared;
      for (int band = 0; band * 4 < c1.width; ++band) {
        double m1 = 0, m2 = 0;
        for (int u = band * 4; u < std::min(c1.width, band * 4 + 4); ++u) {
          m1 += c1.p1d[static_cast<size_t>(u)];
          m2 += c2.p1d[static_cast<size_t>(u)];
        }
        if (m1 > 0 && m2 > 0) shared.push_back(band);
      }
      REQUIRE(shared.size() >= 3);
      int same = 0;
      for (int band : shared)
        same += (std::count(a.begin(), a.end(), band) > 0) ==
                (std::count(b2.begin(), b2.end(), band) > 0);
      if (persistent) CHECK(same == static_cast<int>(shared.size()));
      if (!persistent) differ += same < static_cast<int>(shared.size());
      // the same observation gives the same errors, whichever kind of keying
      CHECK(p.predict(first).p2d == d1.p2d);
      // the wrapper measured its quality on the real observations
      CHECK(p.observed() == 3);
      CHECK(p.iou_mean() > 0);
      CHECK(p.iou_mean() <= 1);
      CHECK(p.silhouettes() == nullptr);
    }
  CHECK(differ > 0);
}

TEST_CASE("perception_error: the bench section, its checks and its recorded IoU",
          "[perception_error]") {
  BenchConfig c;
  c.policies = {"dar", "mdar", "belief"};
  c.occluders = {4};
  c.scenes = 3;
  apply_bench_setting(c, "perception_error.kind=blur", "--set");
  apply_bench_setting(c, "perception_error.strength=3", "--set");
  finalize_bench_config(c);
  CHECK(bench_config_to_json(c)["perception_error"]["kind"] == "blur");
  BenchConfig plain;
  CHECK_FALSE(bench_config_to_json(plain).contains("perception_error"));
  BenchRunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const BenchResult a = run_bench(c, one), b = run_bench(c, two);
  REQUIRE(a.rollouts.size() == b.rollouts.size());
  int degraded = 0;  // rollouts whose P_t the blur changed by the metric (a broad P_t may not)
  for (size_t i = 0; i < a.rollouts.size(); ++i) {
    CHECK(a.rollouts[i].trace_hash == b.rollouts[i].trace_hash);
    CHECK(a.rollouts[i].perception_iou == b.rollouts[i].perception_iou);
    CHECK(a.rollouts[i].perception_iou > 0);
    CHECK(a.rollouts[i].perception_iou <= 1);
    degraded += a.rollouts[i].perception_iou < 1;
    // and it round-trips through the result file
    const Json j = rollout_record_to_json(a.rollouts[i]);
    CHECK(rollout_record_from_json(j, "r").perception_iou == a.rollouts[i].perception_iou);
  }
  CHECK(degraded > 0);
  BenchConfig bad;
  apply_bench_setting(bad, "perception_error.kind=missed", "--set");
  apply_bench_setting(bad, "perception_error.strength=2", "--set");
  CHECK_THROWS_WITH(finalize_bench_config(bad),
                    Catch::Contains("bench.perception_error.strength must be in [0, 1]"));
  CHECK_THROWS_WITH(apply_bench_setting(bad, "perception_error.kind=fog", "--set"),
                    Catch::Contains("perception_error.kind"));
}
