#include "laxray/policies/lookahead.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "laxray/base/error.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/perception/predict.hpp"
#include "laxray/policies/policy_common.hpp"

namespace laxray {

const std::vector<float>& ImagePrediction::empty_depth_for(const Observation& obs) {
  // the empty shelf's depth depends only on the set-up: computed once per set-up
  if (empty_depth_.empty() || !(obs.camera == camera_) || !(obs.shelf == shelf_)) {
    empty_depth_ = empty_shelf_depth(obs.camera, obs.shelf);
    camera_ = obs.camera;
    shelf_ = obs.shelf;
  }
  return empty_depth_;
}

Observation ImagePrediction::next(const Observation& obs, const PushAction& push,
                                  PixelRect& changed) {
  return predict_after_push(obs, empty_depth_for(obs), push, &changed);
}

void ImagePrediction::next_into(const Observation& obs, const PushAction& push,
                                const PixelRect& box, Observation& scratch, PixelRect& changed) {
  predict_after_push_into(obs, empty_depth_for(obs), push, &box, scratch, &changed);
}

namespace {

// one pixel's share of an observation key: a 64-bit mix (a murmur-style finaliser) of its
// index and values, with a different offset for each half of the key
inline uint64_t mix64(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdull;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ull;
  x ^= x >> 33;
  return x;
}
inline ObservationKey pixel_key(const Observation& obs, size_t p) {
  uint32_t bits;
  std::memcpy(&bits, &obs.depth[p], 4);
  const uint64_t w = (static_cast<uint64_t>(bits) << 32) |
                     (static_cast<uint64_t>(obs.labels[p]) << 8) | obs.target_mask[p];
  return {mix64(w ^ (p * 0x9e3779b97f4a7c15ull)),
          mix64(w + p * 0xc2b2ae3d27d4eb4full + 0x165667b1ull)};
}

bool no_mass(const std::vector<double>& p) {
  for (double v : p)
    if (v > 0) return false;
  return true;
}

int flagged(const std::vector<uint8_t>& flags) {
  int n = 0;
  for (uint8_t f : flags) n += f ? 1 : 0;
  return n;
}

}  // namespace

ObservationKey observation_key(const Observation& obs) {
  ObservationKey k;
  for (size_t p = 0; p < obs.pixels(); ++p) {
    const ObservationKey q = pixel_key(obs, p);
    k.a += q.a;
    k.b += q.b;
  }
  return k;
}

ObservationKey observation_key_update(const ObservationKey& parent_key, const Observation& parent,
                                      const Observation& obs, const PixelRect& changed) {
  ObservationKey k = parent_key;
  const int W = obs.width();
  // only pixels that differ move the sums
  for (int v = std::max(0, changed.v0); v < std::min(obs.height(), changed.v1); ++v)
    for (int u = std::max(0, changed.u0); u < std::min(W, changed.u1); ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      if (parent.labels[p] == obs.labels[p] && parent.target_mask[p] == obs.target_mask[p] &&
          std::memcmp(&parent.depth[p], &obs.depth[p], 4) == 0)
        continue;
      const ObservationKey was = pixel_key(parent, p), now = pixel_key(obs, p);
      k.a += now.a - was.a;
      k.b += now.b - was.b;
    }
  return k;
}

Lookahead::Lookahead(Perception& perception, NextObservationModel& model,
                     CandidateOptions candidates, DerOptions options)
    : perception_(perception), model_(model), candidate_options_(candidates), options_(options) {}

double Lookahead::objective(const std::vector<double>& history) const {
  return options_.entropy == DerOptions::Entropy::kPaper ? paper_entropy(history)
                                                         : entropy(history);
}

std::vector<double> Lookahead::encode(const std::vector<double>& history,
                                      const std::vector<double>& predicted) const {
  return options_.entropy == DerOptions::Entropy::kPaper ? history_min(history, predicted)
                                                         : history_update(history, predicted);
}

const std::vector<PushAction>& Lookahead::candidates_of(int node) {
  Node& n = nodes_[static_cast<size_t>(node)];
  if (!n.has_candidates) {
    // a predicted observation's own candidates (no futile memory: the prediction assumes
    // every push moves its object)
    const SceneEstimate est = estimate_objects(*n.obs);
    for (const PushAction& a : candidate_pushes(*n.obs, est, candidate_options_))
      if (options_.cover_rule == DerOptions::CoverRule::kNone ||
          !covers_seen_target_more(est, *est.find(a.label), a))
        n.candidates.push_back(a);
    n.children.assign(n.candidates.size(), -1);
    n.has_candidates = true;
  }
  return n.candidates;
}

namespace {

// copy the rectangle `r` of `from`'s images into `to` (same size)
void restore_rect(const Observation& from, Observation& to, const PixelRect& r) {
  const int W = from.width();
  const int u0 = std::max(0, r.u0), u1 = std::min(W, r.u1);
  if (u0 >= u1) return;
  for (int v = std::max(0, r.v0); v < std::min(from.height(), r.v1); ++v) {
    const size_t p = static_cast<size_t>(v) * W + u0, n = static_cast<size_t>(u1 - u0);
    std::memcpy(&to.depth[p], &from.depth[p], n * sizeof(float));
    std::memcpy(&to.labels[p], &from.labels[p], n);
    std::memcpy(&to.target_mask[p], &from.target_mask[p], n);
  }
}

}  // namespace

int Lookahead::leaf_child(int node, size_t k) {
  Node& parent = nodes_[static_cast<size_t>(node)];
  // one search per label of the parent, not per push (u0 < 0: not searched yet)
  if (parent.boxes.empty()) parent.boxes.assign(256, PixelRect{-1, -1, -1, -1});
  if (scratch_of_ != node) {
    scratch_ = *parent.obs;
    scratch_of_ = node;
  }
  const std::shared_ptr<const Observation> parent_obs = parent.obs;
  const PushAction& push = parent.candidates[k];
  if (parent.boxes[push.label].u0 < 0)
    parent.boxes[push.label] = label_box(*parent_obs, push.label);
  PixelRect changed{0, 0, parent_obs->width(), parent_obs->height()};
  model_.next_into(*parent_obs, push, parent.boxes[push.label], scratch_, changed);
  ++stats_.predictions;
  const ObservationKey key = observation_key_update(parent.key, *parent_obs, scratch_, changed);
  int c;
  auto it = index_.find(key);
  if (it != index_.end()) {
    ++stats_.shared;
    c = it->second;
  } else {
    c = add_node(key, perception_.predict_update(scratch_, *parent_obs, parent.occ, changed,
                                                 PredictMode::kHypothetical));
  }
  nodes_[static_cast<size_t>(node)].children[k] = c;
  restore_rect(*parent_obs, scratch_, changed);
  return c;
}

int Lookahead::child(int node, size_t k, bool keep_observation) {
  int c = nodes_[static_cast<size_t>(node)].children[k];
  if (c >= 0 && (!keep_observation || nodes_[static_cast<size_t>(c)].obs)) return c;
  if (!keep_observation) return leaf_child(node, k);
  // predict (again, when a leaf's observation was dropped and is now needed deeper)
  const Node& parent = nodes_[static_cast<size_t>(node)];
  const std::shared_ptr<const Observation> parent_obs = parent.obs;
  PixelRect changed{0, 0, parent_obs->width(), parent_obs->height()};
  auto next =
      std::make_shared<const Observation>(model_.next(*parent_obs, parent.candidates[k], changed));
  ++stats_.predictions;
  const ObservationKey key = observation_key_update(parent.key, *parent_obs, *next, changed);
  auto it = index_.find(key);
  if (it != index_.end()) {
    ++stats_.shared;
    c = it->second;
  } else {
    c = add_node(key, perception_.predict_update(*next, *parent_obs, parent.occ, changed,
                                                 PredictMode::kHypothetical));
  }
  nodes_[static_cast<size_t>(node)].children[k] = c;
  Node& n = nodes_[static_cast<size_t>(c)];
  if (keep_observation && !n.obs) n.obs = std::move(next);
  return c;
}

int Lookahead::add_node(const ObservationKey& key, Occupancy occ) {
  Node n;
  n.key = key;
  n.occ = std::move(occ);
  n.occ.p2d.clear();  // P(x) is all the lookahead reads
  if (options_.values == DerOptions::Values::kPoseCounts) n.poses = flagged(n.occ.consistent);
  nodes_.push_back(std::move(n));
  ++stats_.nodes;
  const int c = static_cast<int>(nodes_.size()) - 1;
  index_.emplace(key, c);
  return c;
}

void Lookahead::predict_children(int node, bool keep_observation) {
  const size_t count = candidates_of(node).size();
  // the predictions still to make, and the observations that are new (one batch)
  std::vector<std::shared_ptr<const Observation>> next(count);
  std::vector<ObservationKey> keys(count);
  std::vector<const Observation*> batch;
  std::vector<size_t> batch_of(count, SIZE_MAX);  // index into batch, for new observations
  std::unordered_map<ObservationKey, size_t, KeyHash> in_batch;
  for (size_t k = 0; k < count; ++k) {
    const Node& parent = nodes_[static_cast<size_t>(node)];
    const int c = parent.children[k];
    if (c >= 0 && (!keep_observation || nodes_[static_cast<size_t>(c)].obs)) continue;
    PixelRect changed{0, 0, parent.obs->width(), parent.obs->height()};
    next[k] = std::make_shared<const Observation>(
        model_.next(*parent.obs, parent.candidates[k], changed));
    ++stats_.predictions;
    keys[k] = observation_key_update(parent.key, *parent.obs, *next[k], changed);
    if (index_.count(keys[k]) > 0) {
      ++stats_.shared;
      continue;
    }
    auto seen = in_batch.find(keys[k]);
    if (seen != in_batch.end()) {
      ++stats_.shared;
      batch_of[k] = seen->second;
      continue;
    }
    batch_of[k] = batch.size();
    in_batch.emplace(keys[k], batch.size());
    batch.push_back(next[k].get());
  }
  std::vector<Occupancy> occs;
  if (!batch.empty()) occs = perception_.predict_batch(batch, PredictMode::kHypothetical);
  std::vector<int> node_of(batch.size(), -1);
  for (size_t k = 0; k < count; ++k) {
    if (!next[k]) continue;
    int c;
    if (batch_of[k] == SIZE_MAX) {
      c = index_.at(keys[k]);
    } else if (node_of[batch_of[k]] >= 0) {
      c = node_of[batch_of[k]];
    } else {
      c = add_node(keys[k], std::move(occs[batch_of[k]]));
      node_of[batch_of[k]] = c;
    }
    nodes_[static_cast<size_t>(node)].children[k] = c;
    Node& n = nodes_[static_cast<size_t>(c)];
    if (keep_observation && !n.obs) n.obs = std::move(next[k]);
  }
}

std::vector<double> Lookahead::encode_child(const std::vector<double>& history, int c) const {
  const Node& n = nodes_[static_cast<size_t>(c)];
  if (options_.values == DerOptions::Values::kDistribution) return encode(history, n.occ.p1d);
  // P̂ n̂ / n_t: the child's pose counts on the decision's scale (no root poses: no mass to keep)
  std::vector<double> scaled = n.occ.p1d;
  const double factor = root_poses_ > 0 ? static_cast<double>(n.poses) / root_poses_ : 0.0;
  for (double& v : scaled) v *= factor;
  return encode(history, scaled);
}

double Lookahead::best_after(int node, const std::vector<double>& history, int levels) {
  const double here = objective(history);
  if (levels == 0) return here;
  // with the paper's encoding an empty history stays empty (c = 0) whatever follows
  if (options_.entropy == DerOptions::Entropy::kPaper && no_mass(history)) return here;
  const size_t count = candidates_of(node).size();
  if (count == 0) return here;  // no push left: the branch keeps the entropy it reached
  if (perception_.batches()) predict_children(node, levels > 1);
  if (options_.lookahead == DerOptions::Lookahead::kGreedy) {
    // the lowest one-step entropy (first of equals), then on from there
    double best = INFINITY;
    int best_child = -1;
    std::vector<double> best_history;
    for (size_t k = 0; k < count; ++k) {
      const int c = child(node, k, levels > 1);
      std::vector<double> h = encode_child(history, c);
      const double e = objective(h);
      if (e < best - 1e-12) {
        best = e;
        best_child = c;
        best_history = std::move(h);
      }
    }
    return best_after(best_child, best_history, levels - 1);
  }
  double best = INFINITY;
  for (size_t k = 0; k < count && best > 0; ++k) {
    const int c = child(node, k, levels > 1);
    best = std::min(best, best_after(c, encode_child(history, c), levels - 1));
  }
  return best;
}

std::vector<PushAction> Lookahead::continuation(size_t k, const std::vector<double>& history,
                                                int n) {
  std::vector<PushAction> out;
  int node = child(0, k, n > 1);
  std::vector<double> h = encode(history, nodes_[static_cast<size_t>(node)].occ.p1d);
  const bool greedy = options_.lookahead == DerOptions::Lookahead::kGreedy;
  // each level: the push whose best value below (greedy: whose own entropy) is lowest, as
  // best_after chose it
  for (int levels = n - 1; levels > 0; --levels) {
    if (options_.entropy == DerOptions::Entropy::kPaper && no_mass(h)) break;
    const size_t count = candidates_of(node).size();
    if (count == 0) break;
    if (perception_.batches()) predict_children(node, levels > 1);
    double best = INFINITY;
    size_t best_k = 0;
    int best_child = -1;
    std::vector<double> best_history;
    for (size_t j = 0; j < count; ++j) {
      const int c = child(node, j, levels > 1);
      std::vector<double> hj = encode(h, nodes_[static_cast<size_t>(c)].occ.p1d);
      const double v = greedy ? objective(hj) : best_after(c, hj, levels - 1);
      if (v < best - (greedy ? 1e-12 : 0.0)) {
        best = v;
        best_k = j;
        best_child = c;
        best_history = std::move(hj);
      }
    }
    out.push_back(nodes_[static_cast<size_t>(node)].candidates[best_k]);
    node = best_child;
    h = std::move(best_history);
  }
  return out;
}

std::vector<double> Lookahead::scores(const Observation& root, const Occupancy& root_occ,
                                      const std::vector<PushAction>& first,
                                      const std::vector<double>& history, int n) {
  if (n < 1) throw Error("lookahead: the horizon must be >= 1");
  nodes_.clear();
  index_.clear();
  stats_ = {};
  scratch_of_ = -1;
  if (options_.values == DerOptions::Values::kPoseCounts) {
    root_poses_ = flagged(root_occ.consistent);
    if (root_poses_ == 0 && !no_mass(root_occ.p1d))
      throw Error(
          "der.values = pose_counts needs a perception with target poses (the exact oracle); "
          "this one reports none");
  }
  // the root's candidates are the policy's (futile pushes already dropped)
  Node r;
  r.obs = std::make_shared<const Observation>(root);
  r.key = observation_key(root);
  r.occ = root_occ;
  r.has_candidates = true;
  r.candidates = first;
  r.children.assign(first.size(), -1);
  nodes_.push_back(std::move(r));
  if (perception_.batches()) predict_children(0, n > 1);
  std::vector<double> out;
  out.reserve(first.size());
  for (size_t k = 0; k < first.size(); ++k) {
    const int c = child(0, k, n > 1);
    out.push_back(best_after(c, encode_child(history, c), n - 1));
  }
  return out;
}

}  // namespace laxray
