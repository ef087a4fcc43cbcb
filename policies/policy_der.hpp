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

}  // namespace laxray
