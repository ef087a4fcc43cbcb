// How belief scores a first push over its samples (choose_first_push, policies/belief.hpp): the
// mean of the per-sample pushes to reveal, or the share of samples on which it reveals within the
// pushes left, on hand-made per-sample values; and the pushes it counts for that budget, in its
// saved state.
#include <catch2/catch.hpp>

#include "laxray/policies/belief.hpp"
#include "laxray/policies/policy.hpp"
#include "tests/hand_scenes.hpp"

using namespace laxray;
using namespace laxray::test;

namespace {

// scores of two first pushes, A and B, from their values on each sample (equal sample counts),
// the means computed as the planner does and equal visible fractions
BeliefPlanner::Scores two_pushes(const std::vector<double>& a, const std::vector<double>& b) {
  BeliefPlanner::Scores s;
  s.pushes.assign(2, 0.0);
  s.visible.assign(2, 0.5);
  s.votes.assign(2, 0.0);
  for (size_t i = 0; i < a.size(); ++i) {
    s.values.insert(s.values.end(), {a[i], b[i]});
    s.pushes[0] += a[i];
    s.pushes[1] += b[i];
    s.votes[0] += a[i] <= b[i];
    s.votes[1] += b[i] <= a[i];
  }
  for (int k = 0; k < 2; ++k) {
    s.pushes[k] /= static_cast<double>(a.size());
    s.votes[k] /= static_cast<double>(a.size());
  }
  return s;
}

BeliefOptions scored_by(BeliefScore score) {
  BeliefOptions o;
  o.score = score;
  return o;
}

}  // namespace

TEST_CASE("belief score: reveal_chance sees a dead end on a few samples the mean hides",
          "[belief]") {
  const BeliefOptions mean = scored_by(BeliefScore::kMean);
  const BeliefOptions chance = scored_by(BeliefScore::kRevealChance);
  // A: mean 3.5, B: mean 2; B reveals within 10 on every sample, A on 3 of 4: both choose B
  BeliefPlanner::Scores s = two_pushes({1, 1, 1, 11}, {2, 2, 2, 2});
  CHECK(s.pushes[0] == 3.5);
  CHECK(reveal_share(s, 0, 10) == 0.75);
  CHECK(reveal_share(s, 1, 10) == 1.0);
  CHECK(choose_first_push(s, mean, 10) == 1);
  CHECK(choose_first_push(s, chance, 10) == 1);
  // A: mean 3.75 but 12 pushes on one sample; B: mean 4, within 10 on all: the mean takes A,
  // reveal_chance B
  s = two_pushes({1, 1, 1, 12}, {4, 4, 4, 4});
  CHECK(s.pushes[0] == 3.75);
  CHECK(choose_first_push(s, mean, 10) == 0);
  CHECK(choose_first_push(s, chance, 10) == 1);
  // the budget is the pushes left: with 3 left B reveals on none, A on 3 of 4 -> A
  CHECK(reveal_share(s, 1, 3) == 0.0);
  CHECK(choose_first_push(s, chance, 3) == 0);
  // a value equal to the budget reveals within it
  CHECK(reveal_share(s, 0, 12) == 1.0);
  // equal shares fall back to the mean: within 12 both reveal everywhere, A's mean is lower
  CHECK(choose_first_push(s, chance, 12) == 0);
  // equal shares and means: the larger visible fraction, then the earlier candidate
  s = two_pushes({2, 3}, {3, 2});
  CHECK(choose_first_push(s, chance, 10) == 0);
  s.visible[1] = 0.6;
  CHECK(choose_first_push(s, chance, 10) == 1);
  CHECK(choose_first_push(s, mean, 10) == 1);
}

TEST_CASE("belief score: the pushes taken are the policy's state, cleared by reset", "[belief]") {
  Builder b;
  b.target(-0.10, 0.30);
  b.box(-0.15, -0.05, 0.10);
  const Observation obs = observe(b.scene);
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  const std::unique_ptr<Policy> p = make_policy("belief", perception);
  // before the first push the state has no such key (older state files stay valid)
  CHECK(p->save_state().count("belief_pushes") == 0);
  REQUIRE(p->decide(obs).has_action);
  REQUIRE(p->save_state().count("belief_pushes") == 1);
  CHECK(p->save_state().at("belief_pushes") == std::vector<double>{1});
  // restored from a state that lacks the key: none taken; with it: that many
  const std::unique_ptr<Policy> q = make_policy("belief", perception);
  PolicyState s = p->save_state();
  s["belief_pushes"] = {7};
  q->restore_state(s, "s");
  CHECK(q->save_state().at("belief_pushes") == std::vector<double>{7});
  s.erase("belief_pushes");
  q->restore_state(s, "s");
  CHECK(q->save_state().count("belief_pushes") == 0);
  s["belief_pushes"] = {-1};
  CHECK_THROWS_WITH(q->restore_state(s, "s"), Catch::Contains("s.belief_pushes"));
  p->reset();
  CHECK(p->save_state().count("belief_pushes") == 0);
}
