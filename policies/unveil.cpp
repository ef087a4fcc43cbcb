#include "laxray/policies/unveil.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "laxray/base/error.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/perception/predict.hpp"
#include "laxray/policies/policy_common.hpp"

namespace laxray {

void clip_depths(SceneEstimate& est) {
  std::vector<const ObjectEstimate*> behind;
  for (const ObjectEstimate& o : est.objects) behind.push_back(&o);
  if (est.target_seen) behind.push_back(&est.target);
  // the nearest front of a laterally overlapping surface seen farther away
  std::vector<double> back(est.objects.size());
  for (size_t k = 0; k < est.objects.size(); ++k) {
    const ObjectEstimate& a = est.objects[k];
    back[k] = a.z_back;
    for (const ObjectEstimate* b : behind)
      if (b != &a && b->x_min < a.x_max && a.x_min < b->x_max && b->z_front > a.z_front)
        back[k] = std::min(back[k], b->z_front);
  }
  for (size_t k = 0; k < est.objects.size(); ++k) est.objects[k].z_back = back[k];
}

int pose_cost(const Observation& obs, const SilhouetteCache& cache, int pose, double tolerance,
              double visible, const std::vector<uint8_t>* movable) {
  const SilhouetteCache::PoseSilhouette& s = cache.pose(pose);
  const SilhouetteCache::Span* spans = cache.spans(pose);
  const float* depths = cache.depths(pose);
  const uint32_t* first = cache.row_depth_index(pose);
  const float tol = static_cast<float>(tolerance);
  const int W = obs.width();
  // hidden pixels of the silhouette per covering label (kNoObject: the shelf, missing depth)
  int covered[256] = {0};
  int hidden = 0;
  for (int v = s.rect.v0; v < s.rect.v1; ++v) {
    const SilhouetteCache::Span& span = spans[v - s.rect.v0];
    const float* z = depths + first[v - s.rect.v0];
    const size_t row = static_cast<size_t>(v) * W;
    for (int u = span.u0; u < span.u1; ++u) {
      const size_t p = row + u;
      const float d = obs.depth[p];
      if (obs.target_mask[p] || (d > 0 && d > z[u - span.u0] + tol)) continue;
      ++covered[obs.labels[p]];
      ++hidden;
    }
  }
  // at most `allowed` pixels may stay hidden; the objects covering the most move first
  const int allowed = static_cast<int>(std::floor((1.0 - visible) * s.pixel_count + 1e-9));
  if (hidden <= allowed) return 0;
  // what nothing can uncover: the shelf, missing depth, objects with no push
  int fixed = covered[kNoObject];
  std::vector<int> by_object;
  for (int l = 0; l < 256; ++l) {
    if (l == kNoObject || covered[l] == 0) continue;
    if (movable && !(*movable)[static_cast<size_t>(l)])
      fixed += covered[l];
    else
      by_object.push_back(covered[l]);
  }
  if (fixed > allowed) return kUnreachable;
  std::sort(by_object.begin(), by_object.end(), std::greater<int>());
  int cost = 0;
  for (int c : by_object) {
    hidden -= c;
    ++cost;
    if (hidden <= allowed) break;
  }
  return cost;
}

std::vector<int> pose_costs(const Observation& obs, const SilhouetteCache& cache,
                            const std::vector<int>& poses, double tolerance, double visible,
                            const std::vector<uint8_t>* movable) {
  std::vector<int> out(poses.size());
  for (size_t k = 0; k < poses.size(); ++k)
    out[k] = pose_cost(obs, cache, poses[k], tolerance, visible, movable);
  return out;
}

std::vector<int> pose_costs_update(const Observation& obs, const SilhouetteCache& cache,
                                   const std::vector<int>& poses, double tolerance, double visible,
                                   const std::vector<int>& parent_costs, const PixelRect& changed,
                                   const std::vector<uint8_t>* movable) {
  std::vector<int> out = parent_costs;
  if (changed.empty()) return out;
  // a pose whose rectangle misses the change sees the same pixels as in the parent
  for (size_t k = 0; k < poses.size(); ++k) {
    const PixelRect& r = cache.pose(poses[k]).rect;
    if (r.u1 <= changed.u0 || changed.u1 <= r.u0 || r.v1 <= changed.v0 || changed.v1 <= r.v0)
      continue;
    out[k] = pose_cost(obs, cache, poses[k], tolerance, visible, movable);
  }
  return out;
}

UnveilSearch::UnveilSearch(const SilhouetteCache& cache, CandidateOptions candidates,
                           UnveilOptions options, bool cover_rule,
                           const std::vector<float>* empty_depth)
    : cache_(cache),
      candidate_options_(candidates),
      options_(options),
      cover_rule_(cover_rule),
      empty_depth_(empty_depth ? *empty_depth : empty_shelf_depth(cache.camera(), cache.shelf())) {}

double UnveilSearch::pose_value(int cost, int step) const {
  if (cost >= kUnreachable) return 0;
  return std::pow(options_.discount, step - 1) * std::pow(options_.object_weight, cost);
}

double UnveilSearch::mean(const std::vector<double>& values) const {
  if (values.empty()) return 0;
  double sum = 0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

std::vector<double> UnveilSearch::values_after(const std::vector<int>& costs,
                                               const std::vector<double>& values, int step) const {
  // each pose keeps the best step's value along the sequence
  std::vector<double> out(values.size());
  for (size_t k = 0; k < values.size(); ++k)
    out[k] = std::max(values[k], pose_value(costs[k], step));
  return out;
}

UnveilSearch::Node UnveilSearch::expand(const Observation& obs, const Node* parent,
                                        const PixelRect& changed,
                                        const std::vector<PushAction>* pushes) {
  Node n;
  // the observation's own candidates (no futile memory at a predicted observation: the
  // prediction assumes every push moves its object), unless given (the decision's)
  if (pushes) {
    n.pushes = *pushes;
  } else {
    SceneEstimate est = estimate_objects(obs);
    if (options_.clip_depths) clip_depths(est);
    for (const PushAction& a : candidate_pushes(obs, est, candidate_options_))
      if (!cover_rule_ || !covers_seen_target_more(est, *est.find(a.label), a))
        n.pushes.push_back(a);
  }
  n.movable.assign(256, 0);
  for (const PushAction& a : n.pushes) n.movable[a.label] = 1;
  const std::vector<uint8_t>* movable = options_.movable_only ? &n.movable : nullptr;
  // costs: only the poses the change meets, unless the objects that can move changed too
  if (parent && (!options_.movable_only || parent->movable == n.movable))
    n.costs = pose_costs_update(obs, cache_, poses_, options_.depth_tolerance, options_.visible,
                                parent->costs, changed, movable);
  else
    n.costs = pose_costs(obs, cache_, poses_, options_.depth_tolerance, options_.visible, movable);
  return n;
}

double UnveilSearch::best_after(const Observation& obs, const Node& node,
                                const std::vector<double>& values, int step) {
  const double here = mean(values);
  if (step >= options_.horizon) return here;
  // no later step can raise a pose above its value: every pose already at the next step's
  // full value ends the branch
  const double next_full = std::pow(options_.discount, step);
  if (*std::min_element(values.begin(), values.end()) >= next_full) return here;
  double best = here;
  for (const PushAction& a : node.pushes) {
    PixelRect changed{0, 0, obs.width(), obs.height()};
    const Observation next = predict_after_push(obs, empty_depth_, a, &changed);
    ++predictions_;
    const Node child = expand(next, &node, changed, nullptr);
    best = std::max(best,
                    best_after(next, child, values_after(child.costs, values, step + 1), step + 1));
  }
  return best;
}

std::vector<double> UnveilSearch::scores(const Observation& root, const std::vector<int>& poses,
                                         const std::vector<PushAction>& first) {
  std::vector<double> out(first.size(), 0.0);
  if (poses.empty()) return out;
  poses_ = poses;
  const Node r = expand(root, nullptr, PixelRect{}, &first);
  const std::vector<double> zero(poses_.size(), 0.0);
  baseline_ = mean(values_after(r.costs, zero, 1));
  // each first push, then the best continuation of its predicted observation
  for (size_t k = 0; k < first.size(); ++k) {
    PixelRect changed{0, 0, root.width(), root.height()};
    const Observation next = predict_after_push(root, empty_depth_, first[k], &changed);
    ++predictions_;
    const Node child = expand(next, &r, changed, nullptr);
    out[k] = best_after(next, child, values_after(child.costs, zero, 1), 1);
  }
  return out;
}

}  // namespace laxray
