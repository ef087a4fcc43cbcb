// Belief's planner (belief.hpp): the sampled visibility, the horizon and exact searches over a
// sample's pushes, and the choice over the samples (the samples: belief_sample.cpp).
#include "laxray/policies/belief.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_set>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/base/hash.hpp"
#include "laxray/base/push_chain.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/policies/lookahead.hpp"

namespace laxray {

namespace {

// The target's rays in a sample: through every stride-th pixel of its screen rectangle, those
// that meet its prism, with the depth they meet it at.
struct TargetRays {
  std::vector<double> dir;                       // (rays x 3) world directions (camera z = 1)
  std::vector<double> t;                         // (rays) depth of the target along each
  double slope_lo = 0, slope_hi = 0, z_max = 0;  // its lateral view cone and far side
};

// lateral slopes (x - cx) / (z - cz) of a footprint from the camera, for a cheap cull
void slopes(PolygonView p, const double* origin, double& lo, double& hi) {
  lo = kInf;
  hi = -kInf;
  for (size_t k = 0; k < p.n; ++k) {
    const double s = (p.v[k].x - origin[0]) / std::max(p.v[k].z - origin[2], 1e-9);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
}

TargetRays target_rays(const PinholeCamera& cam, const BeliefSample& s,
                       const std::vector<Vec2>& world, int stride) {
  TargetRays r;
  const size_t t = static_cast<size_t>(s.target);
  const PolygonView fp{world.data() + s.offset[t], s.count[t]};
  const Prism prism = make_prism(fp, s.height[t]);
  const PixelRect rect = prism_screen_rect(cam, fp, s.height[t]);
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  for (int v = rect.v0; v < rect.v1; v += stride)
    for (int u = rect.u0; u < rect.u1; u += stride) {
      double d[3];
      cam.ray_direction(u, v, d);
      const double hit = ray_prism_entry(prism, o, d);
      if (!(hit < kInf)) continue;
      r.dir.insert(r.dir.end(), d, d + 3);
      r.t.push_back(hit);
    }
  slopes(fp, o, r.slope_lo, r.slope_hi);
  r.z_max = -kInf;
  for (size_t k = 0; k < fp.n; ++k) r.z_max = std::max(r.z_max, fp.v[k].z);
  return r;
}

// which objects block each ray, as a visible fraction, the objects blocking any ray, and the
// fewest objects to remove (greedily) for `reveal` of the rays to be free
struct Visibility {
  double visible = 0;
  int to_remove = 0;
  std::vector<char> blockers;  // (objects)
};

Visibility visibility(const PinholeCamera& cam, const BeliefSample& s,
                      const std::vector<Vec2>& world, const TargetRays& rays, double reveal) {
  Visibility out;
  const size_t n = s.object_count();
  out.blockers.assign(n, 0);
  const size_t R = rays.t.size();
  if (R == 0) {
    out.to_remove = 1 << 10;
    return out;
  }
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  // the objects that can be in front: in the target's lateral view cone and nearer somewhere
  std::vector<int> near;
  std::vector<Prism> prisms;
  for (size_t i = 0; i < n; ++i) {
    if (static_cast<int>(i) == s.target) continue;
    const PolygonView p{world.data() + s.offset[i], s.count[i]};
    double lo, hi;
    slopes(p, o, lo, hi);
    if (hi < rays.slope_lo || lo > rays.slope_hi || polygon_bounds(p).min_z >= rays.z_max) continue;
    near.push_back(static_cast<int>(i));
    prisms.push_back(make_prism(p, s.height[i]));
  }
  // per ray, a bit per near object that meets it before the target (at most 32 considered)
  std::vector<uint32_t> mask(R, 0);
  const size_t m = std::min<size_t>(near.size(), 32);
  int free_rays = 0;
  for (size_t r = 0; r < R; ++r) {
    const double* d = &rays.dir[3 * r];
    uint32_t bits = 0;
    for (size_t j = 0; j < m; ++j)
      if (ray_prism_entry(prisms[j], o, d) < rays.t[r] - 1e-9) bits |= 1u << j;
    mask[r] = bits;
    free_rays += bits == 0;
  }
  out.visible = static_cast<double>(free_rays) / static_cast<double>(R);
  uint32_t any = 0;
  for (uint32_t b : mask) any |= b;
  for (size_t j = 0; j < m; ++j)
    if (any & (1u << j)) out.blockers[static_cast<size_t>(near[j])] = 1;
  // greedy cover: remove the object whose removal frees the most rays (else blocks the most)
  const size_t need = static_cast<size_t>(std::ceil(reveal * static_cast<double>(R) - 1e-9));
  uint32_t removed = 0;
  size_t freed = static_cast<size_t>(free_rays);
  while (freed < need && removed != any) {
    size_t best = m, best_free = 0, best_block = 0;
    for (size_t j = 0; j < m; ++j) {
      const uint32_t bit = 1u << j;
      if ((removed & bit) || !(any & bit)) continue;
      size_t f = 0, b = 0;
      for (uint32_t x : mask) {
        const uint32_t left = x & ~removed;
        f += left == bit;
        b += (left & bit) != 0;
      }
      if (best == m || f > best_free || (f == best_free && b > best_block)) {
        best = j;
        best_free = f;
        best_block = b;
      }
    }
    removed |= 1u << best;
    freed += best_free;
    ++out.to_remove;
    if (best_free == 0) {  // recount: rays freed only by several removals together
      freed = 0;
      for (uint32_t x : mask) freed += (x & ~removed) == 0;
    }
  }
  if (freed < need) out.to_remove += 1 << 10;  // more than 32 objects in the way
  return out;
}

// The exact search's cheaper tests, on the same rays. Which objects may be in front (as
// visibility() selects them), whether at least `reveal` of the rays are free (stopping once too
// many are blocked), and which objects are the first, in that order, to block some ray: a ray
// is freed only when every object blocking it moves, its first among them, so a push that moves
// none of these cannot reveal more (the optimum's bound, still exact).
struct NearPrisms {
  std::vector<int> index;
  std::vector<Prism> prism;
};

NearPrisms near_prisms(const PinholeCamera& cam, const BeliefSample& s,
                       const std::vector<Vec2>& world, const TargetRays& rays) {
  NearPrisms out;
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  for (size_t i = 0; i < s.object_count(); ++i) {
    if (static_cast<int>(i) == s.target) continue;
    const PolygonView p{world.data() + s.offset[i], s.count[i]};
    double lo, hi;
    slopes(p, o, lo, hi);
    if (hi < rays.slope_lo || lo > rays.slope_hi || polygon_bounds(p).min_z >= rays.z_max) continue;
    out.index.push_back(static_cast<int>(i));
    out.prism.push_back(make_prism(p, s.height[i]));
  }
  return out;
}

bool reveals(const PinholeCamera& cam, const BeliefSample& s, const std::vector<Vec2>& world,
             const TargetRays& rays, double reveal) {
  const size_t R = rays.t.size();
  if (R == 0) return false;
  const NearPrisms near = near_prisms(cam, s, world, rays);
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  const size_t need = static_cast<size_t>(std::ceil(reveal * static_cast<double>(R) - 1e-9));
  size_t blocked = 0, last = 0;
  for (size_t r = 0; r < R; ++r) {
    const double* d = &rays.dir[3 * r];
    // the object that blocked the last ray first: neighbouring rays meet the same objects
    for (size_t k = 0; k < near.prism.size(); ++k) {
      const size_t j = (last + k) % near.prism.size();
      if (ray_prism_entry(near.prism[j], o, d) < rays.t[r] - 1e-9) {
        last = j;
        ++blocked;
        break;
      }
    }
    if (R - blocked < need) return false;
  }
  return true;
}

std::vector<char> first_blockers(const PinholeCamera& cam, const BeliefSample& s,
                                 const std::vector<Vec2>& world, const TargetRays& rays) {
  std::vector<char> out(s.object_count(), 0);
  const NearPrisms near = near_prisms(cam, s, world, rays);
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  for (size_t r = 0; r < rays.t.size(); ++r) {
    const double* d = &rays.dir[3 * r];
    for (size_t j = 0; j < near.prism.size(); ++j)
      if (ray_prism_entry(near.prism[j], o, d) < rays.t[r] - 1e-9) {
        out[static_cast<size_t>(near.index[j])] = 1;
        break;
      }
  }
  return out;
}

}  // namespace

double sample_visible_fraction(const Observation& obs, const BeliefSample& sample, int stride) {
  const PinholeCamera cam(obs.camera);
  const TargetRays rays = target_rays(cam, sample, sample.world, stride);
  return visibility(cam, sample, sample.world, rays, 1.0).visible;
}

// ---- the planner ----

BeliefPlanner::BeliefPlanner(const Observation& obs, const BeliefOptions& options,
                             double blade_thickness, double min_push_distance, bool blade_margin)
    : obs_(obs),
      options_(options),
      blade_(blade_thickness),
      min_push_(min_push_distance),
      blade_margin_(blade_margin) {}

namespace {

// one sample's search: the value (estimated pushes to reveal) of a state reached after `depth`
// pushes
struct SampleSearch {
  const BeliefSample& s;
  const PinholeCamera& cam;
  const BeliefOptions& options;
  double reveal;  // the observation's goal (Observation::reveal)
  Box2 inside;
  double blade, min_push;
  bool blade_margin;
  TargetRays rays;
  Vec2 rays_target_at;
  long& evaluations;

  Visibility look(const std::vector<Vec2>& world) {
    ++evaluations;
    const Vec2 at = world[s.offset[static_cast<size_t>(s.target)]];
    if (at.x != rays_target_at.x || at.z != rays_target_at.z) {
      rays = target_rays(cam, s, world, options.ray_stride);
      rays_target_at = at;
    }
    return visibility(cam, s, world, rays, reveal);
  }
  // The exact search's tests (reveals and first_blockers) on the rays through every pixel of the
  // target's silhouette: whether it is revealed is then read as the render reads it, where a
  // subsample can see 90 % of a target the render shows 86 % of, and plan on a goal it has not
  // reached (the bound stays exact: its blockers are found on the same rays)
  TargetRays fine;
  Vec2 fine_at{kInf, kInf};
  void follow(const std::vector<Vec2>& world) {
    const Vec2 at = world[s.offset[static_cast<size_t>(s.target)]];
    if (at.x != fine_at.x || at.z != fine_at.z) {
      fine = target_rays(cam, s, world, 1);
      fine_at = at;
    }
  }
  bool reveals_at(const std::vector<Vec2>& world) {
    ++evaluations;
    follow(world);
    return reveals(cam, s, world, fine, reveal);
  }
  std::vector<char> blockers_at(const std::vector<Vec2>& world) {
    follow(world);
    return first_blockers(cam, s, world, fine);
  }

  // the pushes to reveal from this state, `depth` pushes in; `vis` is its visibility
  double value(std::vector<Vec2>& world, int depth, const Visibility& vis) {
    if (vis.visible >= reveal) return depth;
    const double estimate = depth + std::max(1, vis.to_remove);
    if (depth >= options.horizon) return estimate;
    std::vector<double> x(s.object_count(), 0.0), z(s.object_count(), 0.0);
    const ChainPolygons polys{&world, s.offset.data(), s.count.data(),
                              static_cast<int>(s.object_count())};
    const std::vector<EdgePush> pushes =
        edge_pushes(polys, inside, s.target, blade, blade_margin, options.half_steps, min_push);
    double best = kInf;
    for (const EdgePush& e : pushes) {
      std::vector<Vec2> child = world;
      const ChainPolygons cp{&child, s.offset.data(), s.count.data(), polys.n};
      const ChainPush pushed =
          push_chain(cp, inside, s.target, false, e.object, {e.distance > 0 ? 1.0 : -1.0, 0.0},
                     std::abs(e.distance), x.data(), z.data());
      if (pushed.moved <= 0) continue;
      // on the last level only a push that moves something in front of the target (or the
      // target) can reveal more: the others are not searched (the optimum's bound)
      if (depth + 1 >= options.horizon) {
        bool may_reveal = false;
        for (int i : pushed.carried)
          may_reveal = may_reveal || vis.blockers[static_cast<size_t>(i)] || i == s.target;
        if (!may_reveal) continue;
      }
      best = std::min(best, value(child, depth + 1, look(child)));
      if (best <= depth + 1) break;  // nothing beats revealing with the next push
    }
    // no push helps within the horizon: the estimate one push on
    return std::min(best, estimate + 1.0);
  }
};

// The exact search of one sample: breadth first over its states (each object's x offset from the
// sample's layout, memoised by those bits), from every first push at once. A state carries a bit
// per first push that reaches it, set only where that push's plans first reach it (breadth first,
// so at their fewest pushes): a push's value is then the depth of the first revealing state that
// carries its bit. Actions at a state beyond the first: the sample's edge pushes (to contact, and
// half), and every seen object pushed either way by each push-grid distance (the optimum's action
// set, privileged/optimal.hpp, less the candidates of observations a sample does not render). The
// optimum's admissible bound: a child is tested for visibility only if its push moved the target
// or an object in front of it; and a level is first expanded with the pushes that may do so, the
// rest only if none revealed (the last level needs no others).
class ExactSearch {
 public:
  ExactSearch(SampleSearch& look, const std::vector<double>& grid, int depth_limit, long max_states,
              bool resolve_all = false)
      : look_(look),
        s_(look.s),
        n_(look.s.object_count()),
        grid_(grid),
        limit_(depth_limit),
        cap_(max_states),
        all_(resolve_all),
        set_(256, Hash{this}, Equal{this}) {}

  // each first push's value (pushes to reveal, itself included) from the root children's offsets
  // (`first`, one offset vector each); false when the search gave up (the cap, or no plan within
  // the depth limit): the caller scores this sample otherwise. With `resolve_all` the search goes
  // on past the sample's best until every first push is resolved or the depth limit is passed;
  // the unresolved ones get the depth limit plus one (or, at the cap, the depth they reached),
  // both lower bounds; false only when no first push reveals within the limit, or at the cap
  // before any did.
  bool run(const std::vector<std::vector<double>>& first, std::vector<double>& values) {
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

  long states() const { return static_cast<long>(size()); }
  // did the last run stop at the cap on states (rather than finding no plan within the limit)?
  bool capped() const { return capped_; }

 private:
  struct Hash {
    const ExactSearch* e;
    size_t operator()(uint32_t s) const {
      return static_cast<size_t>(position_hash(e->dx(s), e->n_));
    }
  };
  struct Equal {
    const ExactSearch* e;
    bool operator()(uint32_t a, uint32_t b) const {
      return std::memcmp(e->dx(a), e->dx(b), e->n_ * sizeof(double)) == 0;
    }
  };

  size_t size() const { return revealed_.size(); }
  const double* dx(uint32_t s) const { return dx_.data() + s * n_; }
  uint64_t* origins(uint32_t s) { return origins_.data() + s * words_; }
  bool any_open(const uint64_t* b, const std::vector<uint64_t>& open) const {
    for (size_t w = 0; w < words_; ++w)
      if (b[w] & open[w]) return true;
    return false;
  }
  bool any(const uint64_t* b) const {
    for (size_t w = 0; w < words_; ++w)
      if (b[w]) return true;
    return false;
  }

  // the state with these offsets (kept once)
  uint32_t add(const double* x) {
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

  // the sample's footprints at a state
  void world_of(uint32_t id, std::vector<Vec2>& world) const {
    world = s_.world;
    const double* x = dx(id);
    for (size_t i = 0; i < n_; ++i)
      if (x[i] != 0)
        for (uint32_t k = 0; k < s_.count[i]; ++k) world[s_.offset[i] + k].x += x[i];
  }

  bool revealing(uint32_t id) {
    if (revealed_[id] < 0) {
      world_of(id, scratch_);
      revealed_[id] = look_.reveals_at(scratch_) ? 1 : 0;
    }
    return revealed_[id] == 1;
  }

  // the bits of `bits` that are new to state `id` become its own and go to the next frontier
  void merge(uint32_t id, const uint64_t* bits, std::vector<uint32_t>& next,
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

  // One frontier state's children at `depth`: pass 0 the pushes whose chain may reach the target
  // or an object in front of it (the pushed object itself, or one not wholly behind it), pass 1
  // the others. Revealing children resolve the first pushes in `bits`. False at the cap.
  bool expand(uint32_t id, const uint64_t* bits, int pass, int depth, std::vector<uint64_t>& open,
              std::vector<double>& values, std::vector<uint32_t>& next,
              std::vector<uint64_t>& next_bits) {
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
          push_chain(cp, look_.inside, s_.target, false, e.object,
                     {e.distance > 0 ? 1.0 : -1.0, 0.0}, std::abs(e.distance), x.data(), z.data());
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

  SampleSearch& look_;
  const BeliefSample& s_;
  size_t n_;
  const std::vector<double>& grid_;
  int limit_;
  long cap_;
  bool all_ = false;
  bool capped_ = false;
  size_t words_ = 1;
  bool values_set_ = false;
  std::vector<double> dx_;         // (states x objects)
  std::vector<uint64_t> origins_;  // (states x words) the first pushes that reached it
  std::vector<int8_t> revealed_;   // (states) 1: reveals, 0: not, -1: not traced yet
  std::vector<int32_t> stamp_;     // (states) its entry in the next frontier, -1: none
  std::vector<Vec2> scratch_;
  std::unordered_set<uint32_t, Hash, Equal> set_;
};

}  // namespace

BeliefPlanner::Scores BeliefPlanner::score(const std::vector<BeliefSample>& samples,
                                           const std::vector<PushAction>& first, int budget) {
  const bool chance = options_.score == BeliefScore::kRevealChance;
  const int limit =
      chance ? std::max(1, std::min(options_.exact_depth, budget)) : options_.exact_depth;
  Scores out;
  out.pushes.assign(first.size(), 0.0);
  out.visible.assign(first.size(), 0.0);
  out.votes.assign(first.size(), 0.0);
  if (samples.empty()) return out;
  const PinholeCamera cam(obs_.camera);
  const Box2 inside{-0.5 * obs_.shelf.width, 0.0, 0.5 * obs_.shelf.width, obs_.shelf.depth};
  const std::vector<double> grid = push_distance_grid(min_push_, obs_.shelf.width);
  for (const BeliefSample& s : samples) {
    SampleSearch search{s,         cam,           options_, obs_.reveal,  inside,      blade_,
                        min_push_, blade_margin_, {},       {kInf, kInf}, evaluations_};
    std::vector<double> z(s.object_count(), 0.0);
    std::vector<double> values(first.size());
    std::vector<std::vector<Vec2>> worlds(first.size(), s.world);
    std::vector<std::vector<double>> offsets(first.size(),
                                             std::vector<double>(s.object_count(), 0.0));
    std::vector<Visibility> seen(first.size());
    for (size_t a = 0; a < first.size(); ++a) {
      const int object = s.object_of_label(first[a].label);
      if (object >= 0) {
        const ChainPolygons cp{&worlds[a], s.offset.data(), s.count.data(),
                               static_cast<int>(s.object_count())};
        push_chain(cp, inside, s.target, false, object, {first[a].distance > 0 ? 1.0 : -1.0, 0.0},
                   std::abs(first[a].distance), offsets[a].data(), z.data());
      }
      seen[a] = search.look(worlds[a]);
      out.visible[a] += seen[a].visible;
    }
    // the exact search where asked for; the horizon's where it is not, or where it gave up
    bool exact = false, capped = false;
    if (options_.search == BeliefSearch::kExact) {
      ExactSearch e(search, grid, limit, options_.max_states, chance);
      exact = e.run(offsets, values);
      exact_states_ += e.states();
      exact_fallbacks_ += !exact;
      capped = e.capped();
    }
    if (!exact)
      for (size_t a = 0; a < first.size(); ++a) {
        values[a] = search.value(worlds[a], 1, seen[a]);
        // reveal_chance: no first push reveals within the limit on this sample (not capped), so
        // none may count as revealing here, whatever the horizon's estimate
        if (chance && options_.search == BeliefSearch::kExact && !capped)
          values[a] = std::max(values[a], static_cast<double>(limit + 1));
      }
    out.values.insert(out.values.end(), values.begin(), values.end());
    for (size_t a = 0; a < first.size(); ++a) out.pushes[a] += values[a];
    // this sample's vote goes to every push that is fastest on it
    const double best = *std::min_element(values.begin(), values.end());
    for (size_t a = 0; a < first.size(); ++a) out.votes[a] += values[a] <= best + 1e-9;
  }
  for (size_t a = 0; a < first.size(); ++a) {
    out.pushes[a] /= static_cast<double>(samples.size());
    out.visible[a] /= static_cast<double>(samples.size());
    out.votes[a] /= static_cast<double>(samples.size());
  }
  return out;
}

double reveal_share(const BeliefPlanner::Scores& scores, size_t k, int budget) {
  const size_t A = scores.pushes.size();
  if (A == 0 || scores.values.size() < A) return 0;
  const size_t n = scores.values.size() / A;
  size_t hits = 0;
  for (size_t i = 0; i < n; ++i) hits += scores.values[i * A + k] <= budget + 1e-9;
  return static_cast<double>(hits) / static_cast<double>(n);
}

int choose_first_push(const BeliefPlanner::Scores& s, const BeliefOptions& options, int budget) {
  const size_t A = s.pushes.size();
  if (A == 0) return -1;
  // reveal_chance ranks by the share first; where the shares tie, by the rules of `mean`
  const bool chance = options.score == BeliefScore::kRevealChance;
  std::vector<double> share(A, 0.0);
  if (chance)
    for (size_t k = 0; k < A; ++k) share[k] = reveal_share(s, k, budget);
  // is push k better than push b: by the share (reveal_chance), the votes (vote), then the mean,
  // then the visible fraction; equal ones keep the earlier candidate
  auto better = [&](size_t k, size_t b) {
    constexpr double kEps = 1e-9;
    if (chance && std::abs(share[k] - share[b]) > kEps) return share[k] > share[b];
    if (options.vote && std::abs(s.votes[k] - s.votes[b]) > kEps) return s.votes[k] > s.votes[b];
    if (s.pushes[k] < s.pushes[b] - kEps) return true;
    return s.pushes[k] <= s.pushes[b] + kEps && s.visible[k] > s.visible[b] + kEps;
  };
  int chosen = 0;
  for (size_t k = 1; k < A; ++k)
    if (better(k, static_cast<size_t>(chosen))) chosen = static_cast<int>(k);
  return chosen;
}

}  // namespace laxray
