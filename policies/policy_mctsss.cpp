// MCTSSS (policy_mctsss.hpp): UCT over pushes and pick-and-places on predicted observations.
#include "laxray/policies/policy_mctsss.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "laxray/base/camera.hpp"
#include "laxray/base/empty_depth_cache.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/perception/predict.hpp"
#include "laxray/policies/lookahead.hpp"
#include "laxray/policies/policy_common.hpp"
#include "laxray/policies/stacked_choice.hpp"

namespace laxray {

const OptionTable<MctsssOptions>& mctsss_option_table() {
  using M = MctsssOptions;
  static const OptionTable<M> table = [] {
    OptionTable<M> t;
    t.choice("actions", &M::actions,
             {{"all", StackedActions::kAll}, {"pushes", StackedActions::kPushes}},
             "pushes and pick-and-places, or pushes only (the ablation)")
        .integer("simulations", &M::simulations, closed(1, 100000),
                 "simulations per decision (each expands one predicted observation)")
        .integer("depth", &M::depth, closed(1, 10), "actions along a simulated path")
        .real("exploration", &M::exploration, at_least(0), "UCT's constant c")
        .seed("seed", &M::seed, "base seed of the expansion order's draws (keyed by observation)")
        .include(&M::pick_place, pick_place_option_table())
        .include(&M::pushes, stacked_push_option_table());
    return t;
  }();
  return table;
}

namespace {

// a node's action; its score (DAR's area reduction at the node) is the expansion order
using TreeAction = StackedCandidate;

struct Node {
  std::shared_ptr<const Observation> obs;
  Occupancy occ;
  std::vector<double> history;  // P̂' here (P'_t at the root)
  double value = 0;             // (c_t - ĉ) / c_t
  int depth = 0;
  bool has_actions = false;
  std::vector<TreeAction> actions;  // in expansion order
  std::vector<int> children;        // -1 until expanded
  size_t expanded = 0;
  int visits = 0;
  double total = 0;
};

class MctsssPolicy : public StackedPolicy {
 public:
  using StackedPolicy::StackedPolicy;
  std::string name() const override { return "mctsss"; }

  Decision decide(const Observation& obs) override {
    Occupancy root_occ;
    Decision d = perceive(perception_, obs, memory_, true, &root_occ, options_.history);
    const CandidateSet set = policy_candidates(obs, memory_, options_.candidates);
    pick_memory_.update(set.estimate);
    const MctsssOptions& m = options_.mctsss;
    // the empty shelf behind a picked object: computed once per set-up, not per decision
    empty_depth_ = &empty_cache_.of(obs);
    nodes_.clear();
    Node root;
    root.obs = std::make_shared<const Observation>(obs);
    root.occ = std::move(root_occ);
    root.history = d.history_after;
    nodes_.push_back(std::move(root));
    c0_ = paper_entropy(d.history_after);
    const ObservationKey key = observation_key(obs);
    Rng rng(stream_key(m.seed, {key.a, key.b}));
    set_actions(0, &set, rng);
    d.candidates = static_cast<int>(nodes_[0].actions.size());
    for (int s = 0; s < m.simulations && !nodes_[0].actions.empty(); ++s) simulate(rng);
    // the most visited first action; ties: the higher mean value, then the expansion order
    const Node& r = nodes_[0];
    int best = -1;
    for (size_t k = 0; k < r.expanded; ++k) {
      const Node& c = nodes_[static_cast<size_t>(r.children[k])];
      if (best < 0) {
        best = static_cast<int>(k);
        continue;
      }
      const Node& b = nodes_[static_cast<size_t>(r.children[static_cast<size_t>(best)])];
      const double qc = c.total / c.visits, qb = b.total / b.visits;
      if (c.visits > b.visits || (c.visits == b.visits && qc > qb + 1e-12))
        best = static_cast<int>(k);
    }
    if (best >= 0) {
      const TreeAction& a = r.actions[static_cast<size_t>(best)];
      const Node& c = nodes_[static_cast<size_t>(r.children[static_cast<size_t>(best)])];
      d.has_action = true;
      d.score = c.total / c.visits;
      d.kind = a.kind;
      if (a.kind == ActionKind::kPush)
        d.action = a.push.action;
      else
        d.pick_place = a.pick_place.action;
    }
    remember_push(memory_, d, set.estimate);
    finish_decision(d, set.estimate, m.pick_place);
    nodes_.clear();
    return d;
  }

 private:
  // the node's actions (the root's from the policy's candidates, with the futile ones dropped),
  // DAR's cover rule applied, ordered by their area reduction on the node's P̂' (descending;
  // equal ones in a seeded random order)
  void set_actions(int n, const CandidateSet* root_set, Rng& rng) {
    Node& node = nodes_[static_cast<size_t>(n)];
    const Observation& obs = *node.obs;
    SceneEstimate est_storage;
    std::vector<PushAction> pushes;
    if (root_set) {
      pushes = root_set->pushes;
    } else {
      est_storage = estimate_objects(obs);
      if (!options_.mctsss.pushes.levels)
        pushes = candidate_pushes(obs, est_storage, options_.candidates);
    }
    const SceneEstimate& est = root_set ? root_set->estimate : est_storage;
    const StackedPushOptions& sp = options_.mctsss.pushes;
    std::vector<StackedPush> group_pushes;
    // futile pushes are the root's only (the search's predicted nodes have no past)
    static const SearchMemory no_memory;
    if (sp.levels)
      group_pushes =
          stacked_policy_pushes(obs, est, root_set ? memory_ : no_memory, options_.candidates, sp);
    else
      for (const PushAction& p : pushes) group_pushes.push_back({p, {p.label}, {p.pixel_shift}});
    std::vector<StackedCandidate> acts =
        scored_pushes(est, group_pushes, node.history, root_set ? &pick_memory_ : nullptr,
                      options_.mctsss.pick_place);
    if (options_.mctsss.actions == StackedActions::kAll)
      for (StackedCandidate& c :
           scored_pick_places(obs, est, options_.mctsss.pick_place,
                              root_set ? &pick_memory_ : nullptr, node.history))
        acts.push_back(std::move(c));
    std::vector<std::pair<double, size_t>> keyed;
    std::vector<double> draw(acts.size());
    for (size_t k = 0; k < acts.size(); ++k) draw[k] = rng.uniform();
    std::vector<size_t> order(acts.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      if (std::fabs(acts[a].score - acts[b].score) > 1e-12) return acts[a].score > acts[b].score;
      return draw[a] < draw[b];
    });
    node.actions.clear();
    for (size_t k : order) node.actions.push_back(acts[k]);
    node.children.assign(node.actions.size(), -1);
    node.has_actions = true;
  }

  // the observation after an action, with the rectangle outside which it equals `obs`
  Observation predict(const Observation& obs, const TreeAction& a, PixelRect& changed) {
    if (a.kind == ActionKind::kPush) {
      NextObservationModel& model =
          options_.next_observation ? *options_.next_observation : image_model_;
      return predict_stacked_push(model, obs, a.push, changed);
    }
    Observation next = obs;
    const PickPlaceCandidate& c = a.pick_place;
    const int W = obs.width();
    // the picked object's pixels show the empty shelf
    const PixelRect box = label_box(obs, c.action.label);
    for (int v = box.v0; v < box.v1; ++v)
      for (int u = box.u0; u < box.u1; ++u) {
        const size_t p = static_cast<size_t>(v) * W + u;
        if (next.labels[p] != c.action.label) continue;
        next.labels[p] = kNoObject;
        next.depth[p] = (*empty_depth_)[p];
      }
    // its estimated box drawn where it lands
    const PixelRect r = for_each_placed_pixel(obs.camera, W, c, [&](size_t p, int, double t_in) {
      if (next.depth[p] > 0 && !(t_in < next.depth[p])) return false;
      next.depth[p] = static_cast<float>(t_in);
      next.labels[p] = c.action.label;
      next.target_mask[p] = 0;
      return false;
    });
    changed = united(box, r);
    return next;
  }

  // expand action k of node n: its predicted observation, distribution and value
  int expand(int n, size_t k) {
    const Node& parent = nodes_[static_cast<size_t>(n)];
    PixelRect changed;
    Observation next = predict(*parent.obs, parent.actions[k], changed);
    Node c;
    c.occ = perception_.predict_update(next, *parent.obs, parent.occ, changed,
                                       PredictMode::kHypothetical);
    c.history = history_min(parent.history, c.occ.p1d);
    c.value = c0_ > 0 ? (c0_ - paper_entropy(c.history)) / c0_ : 0.0;
    c.depth = parent.depth + 1;
    c.obs = std::make_shared<const Observation>(std::move(next));
    nodes_.push_back(std::move(c));
    const int id = static_cast<int>(nodes_.size()) - 1;
    nodes_[static_cast<size_t>(n)].children[k] = id;
    return id;
  }

  // one simulation: down by UCT to an unexpanded action, expand it, back its value up
  void simulate(Rng& rng) {
    const MctsssOptions& m = options_.mctsss;
    std::vector<int> path = {0};
    int n = 0;
    while (nodes_[static_cast<size_t>(n)].depth < m.depth) {
      if (!nodes_[static_cast<size_t>(n)].has_actions) set_actions(n, nullptr, rng);
      Node& node = nodes_[static_cast<size_t>(n)];
      if (node.actions.empty()) break;
      if (node.expanded < node.actions.size()) {
        const size_t k = node.expanded++;
        n = expand(n, k);
        path.push_back(n);
        break;
      }
      // UCT among the expanded children (the first of equals)
      int best = -1;
      double best_u = -INFINITY;
      const double log_n = std::log(static_cast<double>(std::max(1, node.visits)));
      for (size_t k = 0; k < node.children.size(); ++k) {
        const Node& c = nodes_[static_cast<size_t>(node.children[k])];
        const double u = c.total / c.visits + m.exploration * std::sqrt(log_n / c.visits);
        if (u > best_u + 1e-12) {
          best_u = u;
          best = node.children[k];
        }
      }
      n = best;
      path.push_back(n);
    }
    // a path's value: the best value reached along it (an action sequence may be cut short
    // once the target is revealed)
    double value = 0;
    for (size_t i = 1; i < path.size(); ++i)
      value = std::max(value, nodes_[static_cast<size_t>(path[i])].value);
    for (int i : path) {
      ++nodes_[static_cast<size_t>(i)].visits;
      nodes_[static_cast<size_t>(i)].total += value;
    }
  }

  ImagePrediction image_model_;
  EmptyDepthCache empty_cache_;
  const std::vector<float>* empty_depth_ = nullptr;
  std::vector<Node> nodes_;
  double c0_ = 0;
};

}  // namespace

std::unique_ptr<Policy> make_mctsss_policy(Perception& perception, PolicyOptions options) {
  return std::make_unique<MctsssPolicy>(perception, options);
}

}  // namespace laxray
