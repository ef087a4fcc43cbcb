#pragma once
// DER-n's lookahead (paper §IV-B): "the smallest entropy value ĉ(t+n) at time step t+n
// (assuming optimal actions are taken given the current information)". Each push's next
// observation is predicted (NextObservationModel), its distribution comes from the same
// perception in PredictMode::kHypothetical, and the history is encoded along the sequence:
// P̂'_{t+k} = min(P̂_{t+k}, P̂'_{t+k-1}).
//
// The tree (default) scores a first push by the minimum of ĉ(t+n) over every sequence of n
// pushes that starts with it; candidates at a predicted observation are that observation's
// candidate pushes (candidates.hpp). A branch with no candidate left before level n keeps the
// entropy it reached. Exact savings only:
//   - identical predicted observations (pushes that commute, or reach the same image) share one
//     node: its distribution and candidates are computed once per decision (the key is a 128-bit
//     hash of the images);
//   - a push predicted twice from the same node is predicted once;
//   - a subtree stops as soon as one sequence reaches entropy 0 (no value is lower);
//   - the distribution of a predicted observation is recomputed only for the poses whose
//     silhouettes meet the pixels the push changed (consistent_poses_update,
//     consistency_update.hpp), when the perception is the exact oracle;
//   - a leaf's predicted observation (needed only for its distribution) is written into one
//     scratch image and undone, not copied;
//   - with a perception that batches() (the FCN), a node's children go through it together,
//     one network pass for all of them (the same values as one by one).
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "laxray/perception/perception.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/policies/policy_der.hpp"

namespace laxray {

// What DER-n expects to see after a push, from a real or an already predicted observation.
// `changed` receives a pixel rectangle outside which the result equals `obs` (the whole image
// when the model cannot tell).
class NextObservationModel {
 public:
  virtual ~NextObservationModel() = default;
  virtual Observation next(const Observation& obs, const PushAction& push, PixelRect& changed) = 0;
  // The same prediction written into `scratch`, which equals `obs` on entry; restoring `changed`
  // from `obs` makes it equal `obs` again (DER-n's leaves: no copy of the image per push). `box`
  // is the pushed label's pixel rectangle in `obs` (predict.hpp's label_box), a hint. By
  // default a copy of next().
  virtual void next_into(const Observation& obs, const PushAction& push, const PixelRect& box,
                         Observation& scratch, PixelRect& changed) {
    (void)box;
    scratch = next(obs, push, changed);
  }
};

// The paper's model (predict.hpp): translate the pushed object's pixels across the image.
class ImagePrediction : public NextObservationModel {
 public:
  Observation next(const Observation& obs, const PushAction& push, PixelRect& changed) override;
  void next_into(const Observation& obs, const PushAction& push, const PixelRect& box,
                 Observation& scratch, PixelRect& changed) override;

 private:
  const std::vector<float>& empty_depth_for(const Observation& obs);
  std::vector<float> empty_depth_;  // (height x width) empty-shelf depth of the set-up
  Camera camera_;                   // the set-up empty_depth_ was computed for
  Shelf shelf_;
};

// 128-bit hash of an observation's images (depth bits, labels, target mask): two independent
// sums of a 64-bit mix of (pixel index, its values), so a prediction's key follows from its
// parent's by the pixels that changed
struct ObservationKey {
  uint64_t a = 0, b = 0;
  bool operator==(const ObservationKey& o) const { return a == o.a && b == o.b; }
};
ObservationKey observation_key(const Observation& obs);
// the key of `obs`, which equals `parent` (key `parent_key`) outside `changed`
ObservationKey observation_key_update(const ObservationKey& parent_key, const Observation& parent,
                                      const Observation& obs, const PixelRect& changed);

// One decision's lookahead. Not thread-safe; build one per decision (or call reset()).
class Lookahead {
 public:
  Lookahead(Perception& perception, NextObservationModel& model, CandidateOptions candidates,
            DerOptions options);

  // ĉ(t+n) for each of `first` (pushes from `root`, whose distribution from this perception
  // is `root_occ`), with `history` = P'_t and n >= 1
  std::vector<double> scores(const Observation& root, const Occupancy& root_occ,
                             const std::vector<PushAction>& first,
                             const std::vector<double>& history, int n);

  // after scores(): the pushes that follow first[k] in its best sequence (the first of equals at
  // each level; with the greedy lookahead its greedy continuation), at most n - 1 of them (fewer
  // where a branch runs out of pushes or reaches entropy 0 with the paper's encoding)
  std::vector<PushAction> continuation(size_t k, const std::vector<double>& history, int n);

  // the objective and the history encoding of the chosen variant
  double objective(const std::vector<double>& history) const;
  std::vector<double> encode(const std::vector<double>& history,
                             const std::vector<double>& predicted) const;

  struct Stats {
    long nodes = 0;        // distinct predicted observations (perception calls)
    long predictions = 0;  // next-observation predictions
    long shared = 0;       // predictions that reached an observation already known
  };
  const Stats& stats() const { return stats_; }

 private:
  struct Node {
    std::shared_ptr<const Observation> obs;  // null when not needed (leaves)
    ObservationKey key;
    Occupancy occ;  // P̂ (p1d) of this observation, and the oracle's flags for updates
    bool has_candidates = false;
    std::vector<PushAction> candidates;
    std::vector<int> children;     // node of each candidate, -1 until predicted
    std::vector<PixelRect> boxes;  // (256) label_box(*obs, label), found on first use
    int poses = 0;                 // the poses occ's P̂ is spread over (der.values pose_counts)
  };
  struct KeyHash {
    size_t operator()(const ObservationKey& k) const { return static_cast<size_t>(k.a ^ k.b); }
  };

  int child(int node, size_t candidate, bool keep_observation);
  // a child whose observation is not kept (a leaf), predicted in scratch_
  int leaf_child(int node, size_t candidate);
  // every child of `node` predicted at once, their distributions in one predict_batch (for a
  // perception that batches(): the same nodes and values as child() one by one)
  void predict_children(int node, bool keep_observation);
  int add_node(const ObservationKey& key, Occupancy occ);
  const std::vector<PushAction>& candidates_of(int node);
  double best_after(int node, const std::vector<double>& history, int levels);
  // the history after the step to node `c`: encode(history, c's P̂), with der.values pose_counts
  // P̂ first put on the decision's scale (times c's poses over the root's)
  std::vector<double> encode_child(const std::vector<double>& history, int c) const;

  Perception& perception_;
  NextObservationModel& model_;
  CandidateOptions candidate_options_;
  DerOptions options_;
  std::vector<Node> nodes_;
  std::unordered_map<ObservationKey, int, KeyHash> index_;
  Stats stats_;
  // a leaf's predicted observation is written here (equal to node scratch_of_'s observation
  // between predictions) instead of into a new copy
  Observation scratch_;
  int scratch_of_ = -1;
  int root_poses_ = 0;  // the poses of the decision's P_t (der.values pose_counts)
};

}  // namespace laxray
