#pragma once
// Belief's planner on one sample (belief.hpp), shared by its two searches: the target's rays, the
// visibility read on them, and the horizon search (belief.cpp); the exact search builds on them
// (belief_exact.hpp). Internal to the belief policy.
#include <algorithm>
#include <cmath>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/geometry.hpp"
#include "laxray/base/push_chain.hpp"
#include "laxray/policies/belief.hpp"

namespace laxray::belief_detail {

// The target's rays in a sample: through every stride-th pixel of its screen rectangle, those
// that meet its prism, with the depth they meet it at.
struct TargetRays {
  std::vector<double> dir;                       // (rays x 3) world directions (camera z = 1)
  std::vector<double> t;                         // (rays) depth of the target along each
  double slope_lo = 0, slope_hi = 0, z_max = 0;  // its lateral view cone and far side
};

TargetRays target_rays(const PinholeCamera& cam, const BeliefSample& s,
                       const std::vector<Vec2>& world, int stride);

// which objects block each ray, as a visible fraction, the objects blocking any ray, and the
// fewest objects to remove (greedily) for `reveal` of the rays to be free
struct Visibility {
  double visible = 0;
  int to_remove = 0;
  std::vector<char> blockers;  // (objects)
};

Visibility visibility(const PinholeCamera& cam, const BeliefSample& s,
                      const std::vector<Vec2>& world, const TargetRays& rays, double reveal);

// The exact search's cheaper tests, on the same rays (belief.cpp): whether at least `reveal` of
// the rays are free, and which objects are the first, in a fixed order, to block some ray (a push
// that moves none of them cannot reveal more: the optimum's bound, still exact).
bool reveals(const PinholeCamera& cam, const BeliefSample& s, const std::vector<Vec2>& world,
             const TargetRays& rays, double reveal);
std::vector<char> first_blockers(const PinholeCamera& cam, const BeliefSample& s,
                                 const std::vector<Vec2>& world, const TargetRays& rays);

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

}  // namespace laxray::belief_detail
