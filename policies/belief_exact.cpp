// Belief's exact search on one sample (belief_exact.hpp).
#include "laxray/policies/belief_exact.hpp"

#include <algorithm>
#include <cmath>

#include "laxray/base/push_chain.hpp"

namespace laxray::belief_detail {

bool ExactSearch::run(const std::vector<std::vector<double>>& first, std::vector<double>& values) {
  const size_t A = first.size();
  words_ = (A + 63) / 64;
  values.assign(A, 0.0);
  std::vector<uint64_t> open(words_, 0);
  for (size_t a = 0; a < A; ++a) open[a / 64] |= 1ull << (a % 64);
  // depth 1: the first pushes' children
  std::vector<uint32_t> frontier;
  std::vector<uint64_t> frontier_bits;
  int best = 0;
  for (size_t a = 0; a < A; ++a) {
    std::vector<uint64_t> bit(words_, 0);
    bit[a / 64] = 1ull << (a % 64);
    const uint32_t id = add(first[a].data());
    const bool revealed = revealing(id);
    if (revealed) {
      values[a] = 1;
      open[a / 64] &= ~bit[a / 64];
      best = 1;
    }
    merge(id, bit.data(), frontier, frontier_bits);
  }
  for (int depth = 2; best == 0 || (all_ && depth <= limit_ && any(open.data())); ++depth) {
    if (depth > limit_ || !any(open.data())) return false;
    std::vector<uint32_t> next;
    std::vector<uint64_t> next_bits;
    stamp_.assign(size(), -1);
    // the pushes that may reveal first; the others only when none did
    // (resolving all, a level's non-revealing pushes are needed for the deeper levels of the
    // first pushes still open)
    for (int pass = 0; pass < 2 && (best == 0 || all_); ++pass) {
      if (pass == 1 && depth == limit_) break;
      for (size_t f = 0; f < frontier.size(); ++f) {
        uint64_t* bits = &frontier_bits[f * words_];
        for (size_t w = 0; w < words_; ++w) bits[w] &= open[w];
        if (!any(bits)) continue;
        if (!expand(frontier[f], bits, pass, depth, open, values, next, next_bits)) {
          capped_ = true;
          if (!all_ || best == 0) return false;
          // capped after a first push revealed: the open ones reveal no sooner than this depth
          for (size_t a = 0; a < A; ++a)
            if (open[a / 64] >> (a % 64) & 1) values[a] = depth;
          return true;
        }
        if (values_set_ && best == 0) best = depth;
      }
    }
    frontier.swap(next);
    frontier_bits.swap(next_bits);
  }
  // the pushes not resolved: at least one more than the sample's best (resolving all: than the
  // depth limit)
  for (size_t a = 0; a < A; ++a)
    if (open[a / 64] >> (a % 64) & 1) values[a] = (all_ ? limit_ : best) + 1;
  return true;
}

uint32_t ExactSearch::add(const double* x) {
  const uint32_t id = static_cast<uint32_t>(size());
  dx_.insert(dx_.end(), x, x + n_);
  origins_.insert(origins_.end(), words_, 0);
  revealed_.push_back(-1);
  const auto ins = set_.insert(id);
  if (ins.second) return id;
  dx_.resize(dx_.size() - n_);
  origins_.resize(origins_.size() - words_);
  revealed_.pop_back();
  return *ins.first;
}

void ExactSearch::world_of(uint32_t id, std::vector<Vec2>& world) const {
  world = s_.world;
  const double* x = dx(id);
  for (size_t i = 0; i < n_; ++i)
    if (x[i] != 0)
      for (uint32_t k = 0; k < s_.count[i]; ++k) world[s_.offset[i] + k].x += x[i];
}

bool ExactSearch::revealing(uint32_t id) {
  if (revealed_[id] < 0) {
    world_of(id, scratch_);
    revealed_[id] = look_.reveals_at(scratch_) ? 1 : 0;
  }
  return revealed_[id] == 1;
}

void ExactSearch::merge(uint32_t id, const uint64_t* bits, std::vector<uint32_t>& next,
                        std::vector<uint64_t>& next_bits) {
  uint64_t* have = origins(id);
  std::vector<uint64_t> fresh(words_);
  bool any_fresh = false;
  for (size_t w = 0; w < words_; ++w) {
    fresh[w] = bits[w] & ~have[w];
    have[w] |= fresh[w];
    any_fresh = any_fresh || fresh[w];
  }
  if (!any_fresh) return;
  if (id < stamp_.size() && stamp_[id] >= 0) {
    uint64_t* at = &next_bits[static_cast<size_t>(stamp_[id]) * words_];
    for (size_t w = 0; w < words_; ++w) at[w] |= fresh[w];
    return;
  }
  if (id >= stamp_.size()) stamp_.resize(id + 1, -1);
  stamp_[id] = static_cast<int32_t>(next.size());
  next.push_back(id);
  next_bits.insert(next_bits.end(), fresh.begin(), fresh.end());
}

bool ExactSearch::expand(uint32_t id, const uint64_t* bits, int pass, int depth,
                         std::vector<uint64_t>& open, std::vector<double>& values,
                         std::vector<uint32_t>& next, std::vector<uint64_t>& next_bits) {
  values_set_ = false;
  std::vector<Vec2> world;
  world_of(id, world);
  const std::vector<char> front = look_.blockers_at(world);
  const ChainPolygons polys{&world, s_.offset.data(), s_.count.data(), static_cast<int>(n_)};
  std::vector<EdgePush> pushes =
      edge_pushes(polys, look_.inside, s_.target, look_.blade, look_.blade_margin,
                  look_.options.half_steps, look_.min_push);
  for (size_t i = 0; i < n_; ++i) {
    if (s_.label[i] == kNoObject || static_cast<int>(i) == s_.target) continue;
    for (int side : {-1, 1})
      for (double g : grid_) {
        EdgePush e;
        e.object = static_cast<int>(i);
        e.distance = side < 0 ? g : -g;
        pushes.push_back(e);
      }
  }
  // could a push of object i along +x or -x carry the target or a blocker? A polygon meets
  // another in a lateral sweep only where their z ranges overlap and the other is not wholly
  // behind it, so the chains it may start are within that closure (a 1e-6 m margin, as the
  // broad phase's)
  std::vector<Box2> box(n_);
  for (size_t i = 0; i < n_; ++i) box[i] = polygon_bounds(polys.polygon(static_cast<int>(i)));
  std::vector<int8_t> reach(2 * n_, -1);  // (objects x direction) -1: not computed
  std::vector<char> in(n_);
  auto may_reach = [&](int i, double dir) {
    int8_t& r = reach[2 * static_cast<size_t>(i) + (dir > 0)];
    if (r >= 0) return r == 1;
    constexpr double kMargin = 1e-6;
    std::fill(in.begin(), in.end(), 0);
    in[static_cast<size_t>(i)] = 1;
    for (bool grew = true; grew;) {
      grew = false;
      for (size_t a = 0; a < n_; ++a)
        for (size_t b = 0; in[a] && b < n_; ++b) {
          if (in[b] || box[a].max_z < box[b].min_z - kMargin ||
              box[b].max_z < box[a].min_z - kMargin)
            continue;
          if (dir > 0 ? box[b].max_x < box[a].min_x - kMargin
                      : box[b].min_x > box[a].max_x + kMargin)
            continue;
          in[b] = 1;
          grew = true;
        }
    }
    r = 0;
    for (size_t j = 0; j < n_; ++j)
      if (in[j] && (front[j] || static_cast<int>(j) == s_.target)) r = 1;
    return r == 1;
  };
  std::vector<double> x(n_), z(n_, 0.0);
  std::vector<Vec2> child;
  for (const EdgePush& e : pushes) {
    if (may_reach(e.object, e.distance) != (pass == 0)) continue;
    child = world;
    std::copy(dx(id), dx(id) + n_, x.begin());
    const ChainPolygons cp{&child, s_.offset.data(), s_.count.data(), static_cast<int>(n_)};
    const ChainPush pushed =
        push_chain(cp, look_.inside, s_.target, false, e.object, {e.distance > 0 ? 1.0 : -1.0, 0.0},
                   std::abs(e.distance), x.data(), z.data());
    if (pushed.moved <= 0) continue;
    bool may_reveal = false;
    for (int i : pushed.carried)
      may_reveal = may_reveal || front[static_cast<size_t>(i)] || i == s_.target;
    if (!may_reveal && depth == limit_) continue;
    const uint32_t c = add(x.data());
    if (may_reveal && revealing(c)) {
      for (size_t w = 0; w < words_; ++w) {
        const uint64_t hit = bits[w] & open[w];
        for (size_t b = 0; b < 64; ++b)
          if (hit >> b & 1) values[w * 64 + b] = depth;
        open[w] &= ~hit;
      }
      values_set_ = true;
      // every first push this state carries is resolved at this depth, the sample's best: no
      // deeper level follows, so its other children are not needed
      if (!any_open(bits, open)) return true;
      continue;
    }
    if (depth < limit_) merge(c, bits, next, next_bits);
    if (static_cast<long>(size()) >= cap_) return false;
  }
  return true;
}

}  // namespace laxray::belief_detail
