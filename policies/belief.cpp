// Belief's planner (belief.hpp): the sampled visibility, the horizon search over a sample's pushes
// and the choice over the samples (the exact search: belief_exact.cpp; the samples:
// belief_sample.cpp).
#include "laxray/policies/belief.hpp"

#include <algorithm>
#include <cmath>

#include "laxray/base/camera.hpp"
#include "laxray/base/push_chain.hpp"
#include "laxray/policies/belief_exact.hpp"
#include "laxray/policies/belief_search.hpp"

namespace laxray {

using belief_detail::ExactSearch;
using belief_detail::SampleSearch;
using belief_detail::target_rays;
using belief_detail::TargetRays;
using belief_detail::Visibility;
using belief_detail::visibility;

namespace {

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

// The objects that may be in front of the target: in its lateral view cone and nearer somewhere
// (visibility() and the exact search's tests read the rays against these).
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

}  // namespace

namespace belief_detail {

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
  const NearPrisms nearby = near_prisms(cam, s, world, rays);
  const std::vector<int>& near = nearby.index;
  const std::vector<Prism>& prisms = nearby.prism;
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

// The exact search's cheaper tests, on the same rays: whether at least `reveal` of the rays are
// free (stopping once too many are blocked), and which objects are the first, in that order, to
// block some ray: a ray is freed only when every object blocking it moves, its first among them,
// so a push that moves none of these cannot reveal more (the optimum's bound, still exact).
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

}  // namespace belief_detail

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
    SampleSearch search{s,           cam,           options_, obs_.reveal,  inside,       blade_,
                        min_push_,   blade_margin_, {},       {kInf, kInf}, evaluations_, {},
                        {kInf, kInf}};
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
