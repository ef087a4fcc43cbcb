// DER-n (policy_der.hpp): its option table and names, and the policy (paper §IV-B): choose the push
// that is predicted to produce the smallest entropy ĉ(t+n) of the history-encoded distribution n
// steps ahead, assuming the best pushes after it (lookahead.hpp: the tree of n-push sequences, the
// paper's unnormalised entropy, no restart on predicted observations). First pushes whose ĉ(t+n)
// tie (within 1e-9: the prediction sees no difference) are ranked by DAR's area reduction on P'_t
// (our choice, `der.tie_break`). Like DAR, DER-n never covers a partly seen target more (our
// choice, `der.cover_rule`).
#include "laxray/policies/policy_der.hpp"

#include <cmath>

#include "laxray/base/error.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/policies/lookahead.hpp"
#include "laxray/policies/policy_common.hpp"

namespace laxray {

const OptionTable<DerOptions>& der_option_table() {
  using D = DerOptions;
  static const OptionTable<D> table = [] {
    OptionTable<D> t;
    t.choice("entropy", &D::entropy,
             {{"paper", D::Entropy::kPaper}, {"normalised", D::Entropy::kNormalised}},
             "the paper's c on the unnormalised P' (no restart on predictions), or normalised "
             "entropy with restarts")
        .choice("lookahead", &D::lookahead,
                {{"tree", D::Lookahead::kTree}, {"greedy", D::Lookahead::kGreedy}},
                "every n-push sequence, or one greedy continuation")
        .choice("tie_break", &D::tie_break,
                {{"area", D::TieBreak::kAreaReduction}, {"first", D::TieBreak::kFirst}},
                "first pushes whose c tie: DAR's area reduction, or candidate order")
        .choice("cover_rule", &D::cover_rule,
                {{"dar", D::CoverRule::kDar}, {"none", D::CoverRule::kNone}},
                "DAR's rule (never cover a partly seen target more) for DER-n too, or not")
        .choice(
            "values", &D::values,
            {{"distribution", D::Values::kDistribution}, {"pose_counts", D::Values::kPoseCounts}},
            "a predicted step's minimum over the normalised P-hat, or over pose counts on the "
            "decision's scale")
        .choice("execute", &D::execute,
                {{"first", D::Execute::kFirst}, {"sequence", D::Execute::kSequence}},
                "a decision's first push, then a new plan (ours), or its whole planned n-push "
                "sequence, one push per observation, before planning again");
    return t;
  }();
  return table;
}

namespace {

// one of a two-valued option's names, or an error naming the field and both names
template <class E>
E parse_choice(const std::string& text, const std::string& field, const char* first, E first_value,
               const char* second, E second_value) {
  if (text == first) return first_value;
  if (text == second) return second_value;
  throw Error(field + " must be \"" + first + "\" or \"" + second + "\" (got \"" + text + "\")");
}

}  // namespace

const char* der_entropy_name(DerOptions::Entropy e) {
  return e == DerOptions::Entropy::kPaper ? "paper" : "normalised";
}
const char* der_lookahead_name(DerOptions::Lookahead l) {
  return l == DerOptions::Lookahead::kTree ? "tree" : "greedy";
}
const char* der_tie_break_name(DerOptions::TieBreak t) {
  return t == DerOptions::TieBreak::kAreaReduction ? "area" : "first";
}
const char* der_cover_rule_name(DerOptions::CoverRule c) {
  return c == DerOptions::CoverRule::kDar ? "dar" : "none";
}

const char* der_values_name(DerOptions::Values v) {
  return v == DerOptions::Values::kDistribution ? "distribution" : "pose_counts";
}

DerOptions::Entropy parse_der_entropy(const std::string& text, const std::string& field) {
  return parse_choice(text, field, "paper", DerOptions::Entropy::kPaper, "normalised",
                      DerOptions::Entropy::kNormalised);
}
DerOptions::Lookahead parse_der_lookahead(const std::string& text, const std::string& field) {
  return parse_choice(text, field, "tree", DerOptions::Lookahead::kTree, "greedy",
                      DerOptions::Lookahead::kGreedy);
}
DerOptions::TieBreak parse_der_tie_break(const std::string& text, const std::string& field) {
  return parse_choice(text, field, "area", DerOptions::TieBreak::kAreaReduction, "first",
                      DerOptions::TieBreak::kFirst);
}
DerOptions::CoverRule parse_der_cover_rule(const std::string& text, const std::string& field) {
  return parse_choice(text, field, "dar", DerOptions::CoverRule::kDar, "none",
                      DerOptions::CoverRule::kNone);
}

namespace {

class DerPolicy : public MemoryPolicy {
 public:
  using MemoryPolicy::MemoryPolicy;
  std::string name() const override { return "der" + std::to_string(options_.horizon); }

  Decision decide(const Observation& obs) override {
    Occupancy occ;
    Decision d = perceive(perception_, obs, memory_, true, &occ, options_.history);
    const CandidateSet set = policy_candidates(obs, memory_, options_.candidates);
    std::vector<PushAction> cands;
    for (const PushAction& a : set.pushes)
      if (options_.der.cover_rule == DerOptions::CoverRule::kNone ||
          !covers_seen_target_more(set.estimate, *set.estimate.find(a.label), a))
        cands.push_back(a);
    d.candidates = static_cast<int>(cands.size());
    // der.execute sequence: the plan's next push while it is still a candidate
    if (!plan_.empty()) {
      const PushAction next = plan_.front();
      plan_.erase(plan_.begin());
      for (const PushAction& a : cands)
        if (a.label == next.label && a.side == next.side) {
          d.action = a;
          d.has_action = true;
          d.score = plan_score_;
          remember_push(memory_, d, set.estimate);
          return d;
        }
      plan_.clear();
    }
    NextObservationModel& model =
        options_.next_observation ? *options_.next_observation : image_prediction_;
    Lookahead lookahead(perception_, model, options_.candidates, options_.der);
    const std::vector<double> scores =
        lookahead.scores(obs, occ, cands, d.history_after, options_.horizon);
    const bool by_area = options_.der.tie_break == DerOptions::TieBreak::kAreaReduction;
    double best = INFINITY, best_reduction = -INFINITY;
    size_t chosen = 0;
    for (size_t k = 0; k < cands.size(); ++k) {
      const PushAction& a = cands[k];
      const double score = scores[k];
      const double reduction =
          by_area ? area_reduction(*set.estimate.find(a.label), a, d.history_after) : 0.0;
      if (score < best - 1e-9 || (score <= best + 1e-9 && reduction > best_reduction + 1e-12)) {
        best = std::min(best, score);
        best_reduction = reduction;
        d.action = a;
        d.has_action = true;
        d.score = score;
        chosen = k;
      }
    }
    if (d.has_action && options_.der.execute == DerOptions::Execute::kSequence) {
      plan_ = lookahead.continuation(chosen, d.history_after, options_.horizon);
      plan_score_ = d.score;
    }
    remember_push(memory_, d, set.estimate);
    return d;
  }

 protected:
  // the rest of a planned sequence (der.execute sequence), saved only while there is one
  void reset_own() override { plan_.clear(); }
  std::vector<std::string> own_keys() const override { return {"der_plan", "der_plan_score"}; }
  void save_own(PolicyState& s) const override {
    if (plan_.empty()) return;
    std::vector<double>& v = s["der_plan"];
    for (const PushAction& a : plan_)
      v.insert(v.end(), {static_cast<double>(a.label), static_cast<double>(a.side)});
    s["der_plan_score"] = {plan_score_};
  }
  void restore_own(const PolicyState& s, const std::string& source) override {
    plan_.clear();
    auto it = s.find("der_plan");
    if (it == s.end()) return;
    const std::vector<double>& v = it->second;
    if (v.size() % 2 != 0)
      throw Error(source + ".der_plan must hold 2 numbers per push (label, side)");
    for (size_t i = 0; i < v.size(); i += 2) {
      if (!(v[i] >= 1 && v[i] <= 255 && v[i] == std::floor(v[i])))
        throw Error(source + ".der_plan[" + std::to_string(i / 2) +
                    "].label must be an integer in [1, 255]");
      if (v[i + 1] != -1 && v[i + 1] != 1)
        throw Error(source + ".der_plan[" + std::to_string(i / 2) + "].side must be -1 or 1");
      PushAction a;
      a.label = static_cast<uint8_t>(v[i]);
      a.side = static_cast<int>(v[i + 1]);
      plan_.push_back(a);
    }
    auto score = s.find("der_plan_score");
    if (score == s.end() || score->second.size() != 1 || !std::isfinite(score->second[0]))
      throw Error(source + ".der_plan_score must be one finite number (with der_plan)");
    plan_score_ = score->second[0];
  }

 private:
  ImagePrediction image_prediction_;  // the paper's prediction, unless options say otherwise
  std::vector<PushAction> plan_;      // the planned pushes still to execute (object and side)
  double plan_score_ = 0;             // the plan's ĉ(t+n)
};

}  // namespace

std::unique_ptr<Policy> make_der_policy(Perception& perception, PolicyOptions options) {
  return std::make_unique<DerPolicy>(perception, options);
}

}  // namespace laxray
