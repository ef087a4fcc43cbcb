// DER-n as the paper defines it (§IV-B): the unnormalised entropy of the history minimum, the
// tree of n-push sequences (against brute force), the prediction of the next image with a
// partly seen object behind, the incremental oracle and observation keys its speed rests on,
// and the rollouts that used to push one object back and forth.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "laxray/base/rng.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/perception/consistency_update.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/perception/predict.hpp"
#include "laxray/policies/lookahead.hpp"
#include "laxray/policies/policy.hpp"
#include "tests/hand_scenes.hpp"

using namespace laxray;
using test::Builder;
using test::observe;
using test::shared_cache;

namespace {

double plogp(double p) {
  return p > 0 ? -p * std::log(p) : 0.0;
}

// generated scenes of the default generator (Table I's), seeded apart from every other test
Scene generated(int occluders, int index) {
  GeneratorConfig g;
  g.occluders = occluders;
  return generate_scene(
      g, stream_key(913, {static_cast<uint64_t>(occluders), static_cast<uint64_t>(index)}));
}

}  // namespace

TEST_CASE("distribution: the paper's entropy on the unnormalised history", "[der]") {
  // by hand: -sum p log p of the values as they are
  CHECK(paper_entropy({0.5, 0.25, 0.25}) == Approx(1.5 * std::log(2.0)).epsilon(1e-12));
  CHECK(paper_entropy({0.1, 0.2, 0.0}) == Approx(plogp(0.1) + plogp(0.2)).epsilon(1e-12));
  // unlike the normalised entropy it sees mass the min-encoding removed
  CHECK(entropy({0.1, 0.1}) == Approx(entropy({0.5, 0.5})).epsilon(1e-12));
  CHECK(paper_entropy({0.1, 0.1}) < paper_entropy({0.5, 0.5}));
  CHECK(paper_entropy({}) == 0);
  CHECK(paper_entropy({0, 0, 0}) == 0);

  // history minimum: elementwise, kept unnormalised
  const std::vector<double> prev{0.4, 0.4, 0.2, 0.0}, cur{0.1, 0.5, 0.0, 0.4};
  CHECK(history_min(prev, cur) == std::vector<double>{0.1, 0.4, 0.0, 0.0});
  CHECK(history_min({}, cur) == cur);
  // a minimum with no mass left (the prediction reveals every place the target could be) is
  // empty, entropy 0: the best outcome, never a restart
  const std::vector<double> disjoint{0.0, 0.0, 0.3, 0.7}, left{0.6, 0.4, 0.0, 0.0};
  CHECK(history_min(left, disjoint) == std::vector<double>(4, 0.0));
  CHECK(paper_entropy(history_min(left, disjoint)) == 0);
  // the real-observation encoding restarts there instead (perception error), as before
  CHECK(history_update(left, disjoint) == disjoint);
  CHECK(entropy(history_update(left, disjoint)) > 0.5);
}

// a near box in front of a partly seen far box: push the near box away and the pixels it
// uncovers beside the far box show the far box (its depth, its label), the rest the empty shelf
TEST_CASE("predict: a partly seen object behind the pushed one extends into what it uncovers",
          "[der][predict]") {
  Builder b;
  b.target(-0.15, 0.45);
  const int near_box = b.box(-0.06, 0.04, 0.10);
  const int far_box = b.box(0.0, 0.12, 0.30, 0.08);
  validate_scene(b.scene);
  const Observation obs = observe(b.scene);
  const uint8_t near_label = static_cast<uint8_t>(kSegObjectBase + near_box);
  const uint8_t far_label = static_cast<uint8_t>(kSegObjectBase + far_box);
  const SceneEstimate est = estimate_objects(obs);
  REQUIRE(est.find(near_label));
  REQUIRE(est.find(far_label));
  // the push moving the near box left, away from the far box
  PushAction push;
  bool found = false;
  for (const PushAction& a : candidate_pushes(obs, est))
    if (a.label == near_label && a.distance < 0) {
      push = a;
      found = true;
    }
  REQUIRE(found);
  const std::vector<float> empty = empty_shelf_depth(obs.camera, obs.shelf);
  PixelRect changed;
  const Observation next = predict_after_push(obs, empty, push, &changed);

  // the truth after the push, from the simulator
  Scene moved = b.scene;
  push_lateral(moved.model, moved.state, near_box, push.distance);
  const Observation truth = observe(moved);

  const int W = obs.width();
  int from_far = 0, far_right = 0, shelf = 0, outside_changed = 0;
  for (int v = 0; v < obs.height(); ++v)
    for (int u = 0; u < W; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      if (u < changed.u0 || u >= changed.u1 || v < changed.v0 || v >= changed.v1)
        outside_changed += next.depth[p] != obs.depth[p] || next.labels[p] != obs.labels[p];
      // uncovered pixels: the near box was there and is not any more
      if (obs.labels[p] != near_label || next.labels[p] == near_label) continue;
      if (next.labels[p] == far_label) {
        ++from_far;
        // the far box's own depth (its flat front face)
        CHECK(next.depth[p] == Approx(est.find(far_label)->z_front_depth).margin(0.01));
        // where the far box truly is, the prediction is right
        if (truth.labels[p] == far_label) {
          ++far_right;
          CHECK(std::abs(next.depth[p] - truth.depth[p]) < 0.005f);
        }
      } else {
        CHECK(next.labels[p] == kNoObject);
        CHECK(next.depth[p] == empty[p]);
        ++shelf;
      }
    }
  CHECK(outside_changed == 0);
  // both rules are used: rows beside the far box get the far box, the others the shelf
  CHECK(from_far > 50);
  CHECK(far_right > 50);
  CHECK(shelf > 50);
  // the moved box appears shifted by the predicted pixel shift
  int pasted = 0;
  for (size_t p = 0; p < obs.pixels(); ++p) {
    const int u = static_cast<int>(p % W) + push.pixel_shift;
    if (obs.labels[p] == near_label && u >= 0 && u < W)
      pasted += next.labels[p - (p % W) + u] == near_label;
  }
  CHECK(pasted > 500);
}

// every candidate push, and a second push after each, on generated scenes: the incremental
// test of the changed poses gives exactly the full oracle's flags, and the key update the key
TEST_CASE("occupancy: the incremental update equals the full oracle pose for pose",
          "[der][occupancy]") {
  const std::shared_ptr<const SilhouetteCache> cache = shared_cache();
  int compared = 0, changed_poses = 0;
  for (int occluders : {2, 4, 8})
    for (int k = 0; k < 3; ++k) {
      const Scene scene = generated(occluders, k);
      const Observation root = observe(scene);
      const std::vector<uint8_t> root_flags = consistent_poses(root, *cache);
      const ObservationKey root_key = observation_key(root);
      const std::vector<float> empty = empty_shelf_depth(root.camera, root.shelf);
      for (const PushAction& a : candidate_pushes(root, estimate_objects(root))) {
        PixelRect changed;
        const Observation next = predict_after_push(root, empty, a, &changed);
        const std::vector<uint8_t> full = consistent_poses(next, *cache);
        CHECK(consistent_poses_update(next, *cache, {}, root, root_flags, changed) == full);
        CHECK(observation_key_update(root_key, root, next, changed) == observation_key(next));
        // column coverage: updated by the poses whose flag changed, equal to a recount
        const ColumnCoverage cov =
            column_coverage_update(*cache, column_coverage(*cache, root_flags), root_flags, full);
        const ColumnCoverage recount = column_coverage(*cache, full);
        CHECK(cov.count == recount.count);
        CHECK(cov.total == recount.total);
        ++compared;
        for (size_t i = 0; i < full.size(); ++i) changed_poses += full[i] != root_flags[i];
        // one level deeper, from the predicted observation
        const ObservationKey next_key = observation_key(next);
        for (const PushAction& b : candidate_pushes(next, estimate_objects(next))) {
          PixelRect changed2;
          const Observation next2 = predict_after_push(next, empty, b, &changed2);
          CHECK(consistent_poses_update(next2, *cache, {}, next, full, changed2) ==
                consistent_poses(next2, *cache));
          CHECK(observation_key_update(next_key, next, next2, changed2) == observation_key(next2));
          ++compared;
        }
      }
    }
  CHECK(compared > 100);
  CHECK(changed_poses > 100);  // the pushes really change the distribution
  // a change of the seen target: every pose is tested again, still equal
  Builder b;
  b.target(0.0, 0.40);
  b.box(-0.08, 0.02, 0.10);
  const Observation partly = observe(b.scene);
  Observation hidden = partly;
  std::fill(hidden.target_mask.begin(), hidden.target_mask.end(), 0);
  const PixelRect all{0, 0, partly.width(), partly.height()};
  CHECK(consistent_poses_update(hidden, *cache, {}, partly, consistent_poses(partly, *cache),
                                all) == consistent_poses(hidden, *cache));
  // different images, different keys
  CHECK_FALSE(observation_key(partly) == observation_key(hidden));
}

// the oracle perception's incremental prediction (flags, violation counts, column coverage
// carried along a chain of predictions) gives the distribution of a full prediction
TEST_CASE("oracle perception: predict_update equals predict along chains of pushes",
          "[der][occupancy]") {
  // generated scenes (target hidden), and a partly seen target off the pose grid (no pose fits
  // exactly: the best-explaining poses and their capped violation counts)
  std::vector<Scene> scenes;
  for (int occluders : {3, 6})
    for (int k = 0; k < 3; ++k) scenes.push_back(generated(occluders, 30 + k));
  Builder b;
  b.target(0.0, 0.40);
  b.box(-0.08, 0.02, 0.10);
  b.box(0.06, 0.16, 0.22);
  validate_scene(b.scene);
  scenes.push_back(b.scene);
  int compared = 0, best_fit = 0;
  for (const Scene& scene : scenes) {
    {
      const Observation root = observe(scene);
      OraclePerception full(PoseGrid{}, OccupancyOptions{}, shared_cache());
      OraclePerception fast(PoseGrid{}, OccupancyOptions{}, shared_cache());
      full.predict(root);
      Occupancy parent_occ = fast.predict(root);
      Observation parent = root;
      const std::vector<float> empty = empty_shelf_depth(root.camera, root.shelf);
      // three pushes deep, always the first candidate
      for (int depth = 0; depth < 3; ++depth) {
        const std::vector<PushAction> cands = candidate_pushes(parent, estimate_objects(parent));
        if (cands.empty()) break;
        for (const PushAction& a : cands) {
          PixelRect changed;
          const Observation next = predict_after_push(parent, empty, a, &changed);
          const Occupancy want = full.predict(next, PredictMode::kHypothetical);
          const Occupancy got =
              fast.predict_update(next, parent, parent_occ, changed, PredictMode::kHypothetical);
          CHECK(got.consistent == want.consistent);
          CHECK(got.consistent_poses == want.consistent_poses);
          best_fit += want.consistent_poses == 0;
          REQUIRE(got.p1d.size() == want.p1d.size());
          for (size_t u = 0; u < got.p1d.size(); ++u)
            CHECK(got.p1d[u] == Approx(want.p1d[u]).margin(1e-12));
          ++compared;
        }
        PixelRect changed;
        Observation next = predict_after_push(parent, empty, cands[0], &changed);
        parent_occ =
            fast.predict_update(next, parent, parent_occ, changed, PredictMode::kHypothetical);
        parent = std::move(next);
      }
    }
  }
  CHECK(compared > 30);
  CHECK(best_fit > 0);
}

// DER-2 by brute force: every two-push sequence of predicted observations, the paper's history
// minimum and entropy, the minimum over the second push; the lookahead's scores and the policy's
// choice must agree with it
TEST_CASE("der2: the tree search equals brute force over every two-push sequence", "[der]") {
  int checked = 0;
  for (int occluders : {2, 3, 4})
    for (int k = 0; k < 2; ++k) {
      const Scene scene = generated(occluders, 10 + k);
      const Observation obs = observe(scene);
      OraclePerception brute(PoseGrid{}, OccupancyOptions{}, shared_cache());
      const Occupancy root_occ = brute.predict(obs);
      const std::vector<double>& history = root_occ.p1d;  // P'_0 = P_0
      const std::vector<float> empty = empty_shelf_depth(obs.camera, obs.shelf);
      const std::vector<PushAction> first = candidate_pushes(obs, estimate_objects(obs));
      REQUIRE(!first.empty());
      std::vector<double> expected;
      for (const PushAction& a : first) {
        const Observation o1 = predict_after_push(obs, empty, a);
        const std::vector<double> h1 =
            history_min(history, brute.predict(o1, PredictMode::kHypothetical).p1d);
        const std::vector<PushAction> second = candidate_pushes(o1, estimate_objects(o1));
        double best = second.empty() ? paper_entropy(h1) : INFINITY;
        for (const PushAction& b2 : second) {
          const Observation o2 = predict_after_push(o1, empty, b2);
          best = std::min(best, paper_entropy(history_min(
                                    h1, brute.predict(o2, PredictMode::kHypothetical).p1d)));
        }
        expected.push_back(best);
      }
      // the lookahead, with its node sharing, incremental oracle and pruning
      OraclePerception fast(PoseGrid{}, OccupancyOptions{}, shared_cache());
      const Occupancy fast_root = fast.predict(obs);
      ImagePrediction model;
      Lookahead lookahead(fast, model, CandidateOptions{}, DerOptions{});
      const std::vector<double> got = lookahead.scores(obs, fast_root, first, history, 2);
      REQUIRE(got.size() == expected.size());
      for (size_t i = 0; i < got.size(); ++i) CHECK(got[i] == Approx(expected[i]).margin(1e-12));
      // the policy takes a push of the lowest score
      OraclePerception p(PoseGrid{}, OccupancyOptions{}, shared_cache());
      const Decision d = make_policy("der2", p)->decide(obs);
      REQUIRE(d.has_action);
      const double lowest = *std::min_element(expected.begin(), expected.end());
      CHECK(d.score == Approx(lowest).margin(1e-9));
      checked += static_cast<int>(first.size());
    }
  CHECK(checked >= 10);
}

// the scene of the report: DER-1 pushed one object back and forth until the budget ran out,
// because a push that leaves the target nowhere to hide restarted the history (and so scored
// worse than a push that changes nothing). The paper's DER-n reveals the target as DAR does;
// this project's earlier variant (normalised entropy with restart, greedy continuation) is
// still available and still fails.
//
// The report's scene was drawn under this project's earlier protocol (occluders in the target's
// view cone, a 1 cm gap, chains stopping at the target) and the variant ran with its earlier
// candidates (blade margin, futile memory); under the paper's defaults the seed draws another
// scene. (Its name held a ';', which CTest split: it had not run since the defaults changed.)
TEST_CASE("der-n: the back-and-forth scene is solved but the earlier variant still fails",
          "[der]") {
  GeneratorConfig g;
  g.occluders = 2;
  g.view_cone_probability = 0.5;
  g.min_gap = 0.01;
  g.target_contact = SceneModel::TargetContact::kStops;
  const Scene scene = generate_scene(g, 9076500833614487082ull);
  for (const char* name : {"dar", "der1", "der2", "der3"}) {
    INFO(name);
    const RolloutResult r = test::oracle_rollout(scene, name);
    CHECK(r.success);
    CHECK(r.steps.size() <= 3);
  }
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  PolicyOptions old;
  old.der.entropy = DerOptions::Entropy::kNormalised;
  old.der.lookahead = DerOptions::Lookahead::kGreedy;
  old.candidates.blade_margin = true;
  old.candidates.futile_memory = true;
  const std::unique_ptr<Policy> p = make_policy("der1", perception, old);
  const RolloutResult r = run_rollout(scene, *p, RolloutConfig{});
  CHECK_FALSE(r.success);
  CHECK(r.steps.size() == 10);
}

// the done-when rule of the report: on the 50 2-occluder scenes of Table I no DER-n rollout
// pushes one object A, B, A, B (the same object, alternating blade sides, four pushes in a row);
// scene 4 did before DER-n kept DAR's rule of never covering a partly seen target more
TEST_CASE("der-n at 2 occluders: no rollout pushes one object back and forth", "[der]") {
  GeneratorConfig g;
  g.occluders = 2;
  int rollouts = 0;
  for (const char* name : {"der1", "der2", "der3"})
    for (int k = 0; k < 50; ++k) {
      const RolloutResult r =
          test::oracle_rollout(generate_scene(g, bench_scene_seed(0, 2, k)), name);
      ++rollouts;
      for (size_t i = 3; i < r.steps.size(); ++i) {
        const StepRecord *a = &r.steps[i - 3], *b = &r.steps[i - 2], *c = &r.steps[i - 1],
                         *d = &r.steps[i];
        const bool back_and_forth = a->object == b->object && b->object == c->object &&
                                    c->object == d->object && a->action.side != b->action.side &&
                                    a->action.side == c->action.side &&
                                    b->action.side == d->action.side;
        INFO(name << " scene " << k << " step " << i);
        CHECK_FALSE(back_and_forth);
      }
    }
  CHECK(rollouts == 150);
}

// the variants are options: each changes what DER-n optimises, and the tree is at least as low
// as the greedy continuation (a greedy sequence is one of the tree's sequences)
TEST_CASE("der options: the tree is never above the greedy continuation", "[der]") {
  for (int k = 0; k < 3; ++k) {
    const Scene scene = generated(6, 20 + k);
    const Observation obs = observe(scene);
    OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
    const Occupancy occ = perception.predict(obs);
    const std::vector<PushAction> first = candidate_pushes(obs, estimate_objects(obs));
    ImagePrediction model;
    DerOptions greedy;
    greedy.lookahead = DerOptions::Lookahead::kGreedy;
    Lookahead tree(perception, model, {}, DerOptions{}), line(perception, model, {}, greedy);
    const std::vector<double> t = tree.scores(obs, occ, first, occ.p1d, 3);
    const std::vector<double> g = line.scores(obs, occ, first, occ.p1d, 3);
    for (size_t i = 0; i < t.size(); ++i) CHECK(t[i] <= g[i] + 1e-12);
    CHECK(tree.stats().predictions >= line.stats().predictions);
  }
  for (const char* bad : {"Paper", "", "normalized"})
    CHECK_THROWS_WITH(parse_der_entropy(bad, "x.der.entropy"),
                      Catch::Contains("x.der.entropy must be \"paper\" or \"normalised\""));
  CHECK_THROWS_WITH(parse_der_lookahead("deep", "f"), Catch::Contains("\"tree\" or \"greedy\""));
  CHECK_THROWS_WITH(parse_der_tie_break("x", "f"), Catch::Contains("\"area\" or \"first\""));
}

namespace {

// the oracle behind predict_batch, as a perception that batches (each call counted): DER-n's
// lookahead then predicts a node's children together instead of one by one
class BatchingOracle : public Perception {
 public:
  explicit BatchingOracle(OraclePerception& inner) : inner_(inner) {}
  const char* name() const override { return "batching_oracle"; }
  Occupancy predict(const Observation& obs, PredictMode mode) override {
    ++singles;
    return inner_.predict(obs, mode);
  }
  std::vector<Occupancy> predict_batch(const std::vector<const Observation*>& obs,
                                       PredictMode mode) override {
    ++batches_run;
    images += static_cast<long>(obs.size());
    std::vector<Occupancy> out;
    for (const Observation* o : obs) out.push_back(inner_.predict(*o, mode));
    return out;
  }
  bool batches() const override { return true; }
  long singles = 0, batches_run = 0, images = 0;

 private:
  OraclePerception& inner_;
};

// the oracle through predict alone (no incremental update, no batches)
class PredictOnly : public Perception {
 public:
  explicit PredictOnly(OraclePerception& inner) : inner_(inner) {}
  const char* name() const override { return "predict_only"; }
  Occupancy predict(const Observation& obs, PredictMode mode) override {
    return inner_.predict(obs, mode);
  }

 private:
  OraclePerception& inner_;
};

}  // namespace

// batching is an exact saving: the same scores for every first push, every level's new
// observations in one call per node, and no observation perceived twice
TEST_CASE("der-n: a batching perception gives the tree the same scores", "[der]") {
  for (int k = 0; k < 3; ++k)
    for (int n : {1, 2, 3}) {
      const Scene scene = generated(6, 40 + k);
      const Observation obs = observe(scene);
      OraclePerception oracle(PoseGrid{}, OccupancyOptions{}, shared_cache());
      const Occupancy occ = oracle.predict(obs);
      const std::vector<PushAction> first = candidate_pushes(obs, estimate_objects(obs));
      REQUIRE_FALSE(first.empty());
      ImagePrediction model;
      // the same per-observation function both ways: predict (as the FCN, which has no
      // incremental update), one call per child or one batch per node
      BatchingOracle batching(oracle);
      PredictOnly single(oracle);
      Lookahead one_by_one(single, model, {}, DerOptions{}),
          batched(batching, model, {}, DerOptions{});
      const std::vector<double> a = one_by_one.scores(obs, occ, first, occ.p1d, n);
      const std::vector<double> b = batched.scores(obs, occ, first, occ.p1d, n);
      INFO("scene " << k << ", horizon " << n);
      CHECK(a == b);
      CHECK(batching.singles == 0);
      CHECK(batching.batches_run >= 1);
      // each distinct predicted observation once (early stops may skip some one by one)
      CHECK(batching.images == batched.stats().nodes);
      CHECK(batched.stats().nodes >= one_by_one.stats().nodes);
    }
}

// the leaves' prediction in a scratch image: the same observation as a fresh prediction, and
// undone by restoring the changed rectangle, for every candidate push of real observations
TEST_CASE("predict: into a scratch copy equals a fresh prediction and undoes exactly", "[der]") {
  int pushes = 0;
  for (int k = 0; k < 4; ++k) {
    const Observation obs = observe(generated(4 + k, 60 + k));
    const std::vector<float> empty = empty_shelf_depth(obs.camera, obs.shelf);
    Observation scratch = obs;
    for (const PushAction& a : candidate_pushes(obs, estimate_objects(obs))) {
      PixelRect fresh_changed, into_changed;
      const Observation fresh = predict_after_push(obs, empty, a, &fresh_changed);
      const PixelRect box = label_box(obs, a.label);
      predict_after_push_into(obs, empty, a, &box, scratch, &into_changed);
      CHECK(scratch.depth == fresh.depth);
      CHECK(scratch.labels == fresh.labels);
      CHECK(scratch.target_mask == fresh.target_mask);
      CHECK(into_changed.u0 == fresh_changed.u0);
      CHECK(into_changed.v1 == fresh_changed.v1);
      // outside the rectangle nothing changed: restoring it gives the observation back
      const int W = obs.width();
      for (int v = into_changed.v0; v < into_changed.v1; ++v)
        for (int u = into_changed.u0; u < into_changed.u1; ++u) {
          const size_t p = static_cast<size_t>(v) * W + u;
          scratch.depth[p] = obs.depth[p];
          scratch.labels[p] = obs.labels[p];
          scratch.target_mask[p] = obs.target_mask[p];
        }
      CHECK(scratch.depth == obs.depth);
      CHECK(scratch.labels == obs.labels);
      CHECK(scratch.target_mask == obs.target_mask);
      ++pushes;
    }
  }
  CHECK(pushes > 10);
  // an absent label: nothing moves
  const Observation obs = observe(generated(2, 70));
  Observation scratch = obs;
  PixelRect changed{1, 1, 2, 2};
  PushAction none;
  none.label = 250;
  const PixelRect box = label_box(obs, 250);
  CHECK(box.empty());
  predict_after_push_into(obs, empty_shelf_depth(obs.camera, obs.shelf), none, &box, scratch,
                          &changed);
  CHECK(changed.empty());
  CHECK(scratch.labels == obs.labels);
}

// der.values pose_counts: a predicted step's minimum over P̂ n̂ / n_t (pose counts on the
// decision's scale), against that computed by hand from the prediction and the full oracle; some
// pushes create poses the root did not have (two occluders pushed into contact), and the
// reading's scores differ from the default's
TEST_CASE("der-1 pose counts: the minimum over pose counts, by hand", "[der]") {
  auto poses = [](const Occupancy& o) {
    int n = 0;
    for (uint8_t f : o.consistent) n += f ? 1 : 0;
    return n;
  };
  int checked = 0, creates_poses = 0, differs = 0;
  for (int occluders : {2, 3})
    for (int k = 0; k < 4; ++k) {
      const Scene scene = generated(occluders, 20 + k);
      const Observation obs = observe(scene);
      OraclePerception brute(PoseGrid{}, OccupancyOptions{}, shared_cache());
      const Occupancy root = brute.predict(obs);
      const std::vector<double>& history = root.p1d;  // P'_0 = P_0
      const std::vector<float> empty = empty_shelf_depth(obs.camera, obs.shelf);
      const std::vector<PushAction> first = candidate_pushes(obs, estimate_objects(obs));
      OraclePerception fast(PoseGrid{}, OccupancyOptions{}, shared_cache());
      ImagePrediction model;
      DerOptions counts;
      counts.values = DerOptions::Values::kPoseCounts;
      Lookahead by_counts(fast, model, CandidateOptions{}, counts);
      Lookahead by_distribution(fast, model, CandidateOptions{}, DerOptions{});
      const std::vector<double> got = by_counts.scores(obs, fast.predict(obs), first, history, 1);
      const std::vector<double> paper =
          by_distribution.scores(obs, fast.predict(obs), first, history, 1);
      for (size_t i = 0; i < first.size(); ++i) {
        const Occupancy next =
            brute.predict(predict_after_push(obs, empty, first[i]), PredictMode::kHypothetical);
        std::vector<double> scaled = next.p1d;
        for (double& v : scaled) v *= static_cast<double>(poses(next)) / poses(root);
        CHECK(got[i] == Approx(paper_entropy(history_min(history, scaled))).margin(1e-12));
        bool new_pose = false;
        for (size_t p = 0; p < next.consistent.size(); ++p)
          new_pose = new_pose || (next.consistent[p] && !root.consistent[p]);
        creates_poses += new_pose ? 1 : 0;
        differs += std::abs(got[i] - paper[i]) > 1e-9 ? 1 : 0;
        ++checked;
      }
    }
  CHECK(checked >= 10);
  CHECK(creates_poses > 0);
  CHECK(differs > 0);
  // the bench refuses it with a perception without poses
  BenchConfig bc;
  bc.policy.der.values = DerOptions::Values::kPoseCounts;
  bc.perception = "fcn";
  CHECK_THROWS_WITH(finalize_bench_config(bc), Catch::Contains("der.values \"pose_counts\""));
}
