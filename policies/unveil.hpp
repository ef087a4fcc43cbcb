#pragma once
// Unveil (our policy, beyond the paper): choose the push after which the target is predicted
// to be closest to revealed, over the poses it can still be at.
//
// The possible poses S are the oracle's consistent grid poses of the real observation,
// intersected with those of every earlier real observation (the target never moves, so a pose
// ruled out once stays ruled out; the intersection restarts from the present when it would be
// empty). Each pose is equally likely. A pose's cost in an image is the fewest seen objects
// that must move away for at least `visible` of its silhouette to be seen: every hidden pixel
// of the silhouette is covered by exactly one seen surface, so removing the objects that cover
// the most pixels first is optimal; pixels covered by no object (the shelf, missing depth) can
// never be uncovered, and a pose they keep hidden is unreachable. A pose's value is
// object_weight^cost (1 when revealed, 0 when unreachable): the chance of revealing it if each
// object in the way is moved away with probability object_weight.
//
// After a sequence of predicted pushes (predict.hpp, the same image prediction as DER-n) a
// pose keeps the best value of its steps, step j discounted by discount^(j-1) (an earlier
// reveal is better). A push's score is the largest mean value over the sequences of `horizon`
// pushes that start with it. It rewards uncovering poses and, unlike a count of revealed
// poses, penalises pushes that move an object in front of poses the target may be at.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "laxray/base/options.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/perception/occupancy.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/policies/policy_unveil.hpp"

namespace laxray {

// The paper's estimate lets an object extend back as far as it is wide (objects.hpp); where a
// farther seen surface (another object's, or the seen target's) overlaps it laterally, the
// object cannot reach behind that surface: its back is clipped to that surface's front. Without
// this, an object with another one seen behind it often has no candidate push at all (their
// estimated boxes overlap, which candidates.cpp treats as blocked in both directions).
void clip_depths(SceneEstimate& est);

constexpr int kUnreachable = 1 << 20;  // a pose's cost when no push can reveal it

// The cost of grid pose `pose` in `obs` (see above): a silhouette pixel is seen when the target
// is seen there or the surface there lies beyond the silhouette's depth + tolerance; otherwise
// the pixel's label covers it (kNoObject: nothing can uncover it).
// With `movable` (256 flags by label), an object whose flag is 0 counts as nothing can uncover.
int pose_cost(const Observation& obs, const SilhouetteCache& cache, int pose, double tolerance,
              double visible, const std::vector<uint8_t>* movable = nullptr);
// the same for each of `poses`
std::vector<int> pose_costs(const Observation& obs, const SilhouetteCache& cache,
                            const std::vector<int>& poses, double tolerance, double visible,
                            const std::vector<uint8_t>* movable = nullptr);
// the same for `obs`, which equals `parent` (costs `parent_costs`) outside `changed`: only the
// poses whose rectangle meets `changed` are computed again (equal to pose_costs)
std::vector<int> pose_costs_update(const Observation& obs, const SilhouetteCache& cache,
                                   const std::vector<int>& poses, double tolerance, double visible,
                                   const std::vector<int>& parent_costs, const PixelRect& changed,
                                   const std::vector<uint8_t>* movable = nullptr);

// One decision's search over predicted push sequences. Not thread-safe; one per decision.
class UnveilSearch {
 public:
  // `empty_depth`: empty_shelf_depth of the cache's camera and shelf (predict.hpp), computed
  // here when not given
  UnveilSearch(const SilhouetteCache& cache, CandidateOptions candidates, UnveilOptions options,
               bool cover_rule = true, const std::vector<float>* empty_depth = nullptr);

  // the score of each of `first` (pushes from `root`) over the poses `poses` (ascending
  // indices into the cache's grid; empty: every score is 0)
  std::vector<double> scores(const Observation& root, const std::vector<int>& poses,
                             const std::vector<PushAction>& first);

  // the value of a pose of cost `cost` at step `step` >= 1 of a sequence
  double pose_value(int cost, int step) const;

  long predictions() const { return predictions_; }
  // the mean value of the poses at the decision, as if the step were taken with no push
  double baseline() const { return baseline_; }

 private:
  // an observation of the search: its pushes, the labels they move, the poses' costs
  struct Node {
    std::vector<PushAction> pushes;
    std::vector<uint8_t> movable;  // (256) by label
    std::vector<int> costs;        // parallel to poses_
  };
  Node expand(const Observation& obs, const Node* parent, const PixelRect& changed,
              const std::vector<PushAction>* pushes);
  double best_after(const Observation& obs, const Node& node, const std::vector<double>& values,
                    int step);
  double mean(const std::vector<double>& values) const;
  std::vector<double> values_after(const std::vector<int>& costs, const std::vector<double>& values,
                                   int step) const;

  const SilhouetteCache& cache_;
  CandidateOptions candidate_options_;
  UnveilOptions options_;
  bool cover_rule_;
  std::vector<float> empty_depth_;  // the set-up's empty shelf (predict.hpp)
  std::vector<int> poses_;          // S
  long predictions_ = 0;
  double baseline_ = 0;
};

}  // namespace laxray
