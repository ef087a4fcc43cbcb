#pragma once
// DER-n (paper §IV-B): its options and their table (policy_der.cpp: the table and the class;
// lookahead.hpp: the tree search it runs).
#include <memory>
#include <string>

#include "laxray/base/options.hpp"

namespace laxray {

// the longest lookahead: derN for N in [1, kMaxDerHorizon]
constexpr int kMaxDerHorizon = 10;

struct DerOptions {
  // the objective: the paper's c on the unnormalised P' with no restart on predicted
  // observations (an empty minimum = the target would have been revealed: c = 0), or this
  // project's earlier variant: normalised entropy, the history restarting from P̂ when the
  // minimum is empty
  enum class Entropy { kPaper, kNormalised } entropy = Entropy::kPaper;
  // the whole tree of n-push sequences, or one greedy continuation (the lowest one-step entropy
  // at each predicted level, this project's earlier variant)
  enum class Lookahead { kTree, kGreedy } lookahead = Lookahead::kTree;
  // first pushes whose ĉ(t+n) tie (within 1e-9) are ranked by DAR's area reduction on P'_t
  // (our choice), or the first in candidate order wins
  enum class TieBreak { kAreaReduction, kFirst } tie_break = TieBreak::kAreaReduction;
  // DAR's rule applied to DER-n too (our choice: the paper states it for DAR only): pushes that
  // would cover a partly seen target more are not considered, at the decision and at every
  // predicted observation. The paper's entropy rewards such pushes (hiding the target again
  // spreads P̂ over more poses, which lowers the minimum's entropy), so without the rule DER-n
  // can uncover and re-cover a target until its budget ends.
  enum class CoverRule { kDar, kNone } cover_rule = CoverRule::kDar;
  // what a predicted step's history minimum is taken over: the predicted observation's
  // normalised P̂ (the paper's "normalized sum", the default), or pose counts, P̂ times the poses
  // it is spread over, put on the decision's scale (divided by the poses of P_t): a column keeps
  // the count of poses still possible in it, so a push that creates new hiding places (two
  // occluders pushed into contact) no longer lowers the columns still possible by spreading P̂
  // over poses the history has ruled out. Needs a perception with poses (the exact oracle).
  enum class Values { kDistribution, kPoseCounts } values = Values::kDistribution;
  // What a decision executes: its first push, then a new plan on the next observation (§IV-B
  // "chooses the action it predicts will produce the smallest entropy": ours), or the whole
  // planned sequence, one push per observation, before planning again. A planned push is
  // executed as the present observation's candidate of the same object and blade side (its
  // distance the paper's rule on what is seen now); when that push is no candidate any more
  // (its object out of view, no room, the cover rule) the plan is dropped and a new one made.
  enum class Execute { kFirst, kSequence } execute = Execute::kFirst;
};

// its keys (a scenario's "der" object, laxray.Policy("derN", **options), docs/options.md)
const OptionTable<DerOptions>& der_option_table();

class Perception;
class Policy;
struct PolicyOptions;  // policy.hpp, which holds this policy's options as a member

// the policy, built by its row of the built-in policies (registry.cpp)
std::unique_ptr<Policy> make_der_policy(Perception& perception, PolicyOptions options);

// "paper" / "normalised", "tree" / "greedy", "area" / "first", "dar" / "none" (parse throws
// laxray::Error naming `field`)
const char* der_entropy_name(DerOptions::Entropy e);
const char* der_lookahead_name(DerOptions::Lookahead l);
const char* der_tie_break_name(DerOptions::TieBreak t);
DerOptions::Entropy parse_der_entropy(const std::string& text, const std::string& field);
DerOptions::Lookahead parse_der_lookahead(const std::string& text, const std::string& field);
DerOptions::TieBreak parse_der_tie_break(const std::string& text, const std::string& field);
const char* der_cover_rule_name(DerOptions::CoverRule c);
DerOptions::CoverRule parse_der_cover_rule(const std::string& text, const std::string& field);
const char* der_values_name(DerOptions::Values v);

}  // namespace laxray
