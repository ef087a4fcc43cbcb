#pragma once
// Helpers shared by the occupancy oracle tests (test_occupancy*.cpp): small cameras, scenes,
// observations and pixel-level comparisons.
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/privileged/reference_oracle.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/engine/scene.hpp"
#include "laxray/io/scene_io.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/perception/occupancy.hpp"

using namespace laxray;

namespace {

constexpr double kTol = 0.005;  // OccupancyOptions' default depth tolerance
const PoseGrid kSmallGrid{9, 11, 4};

Camera small_camera() {
  Camera c;
  c.width = c.height = 128;
  c.fx = c.fy = 95;
  c.cx = c.cy = 64;
  return c;
}

Observation observe(const Scene& s) {
  Renderer r(s.model);
  r.set_state(s.state);
  Frame f;
  r.render(f);
  return make_observation(s.model, f);
}

int count(const std::vector<uint8_t>& v) {
  int n = 0;
  for (uint8_t x : v) n += x != 0;
  return n;
}

int seen_pixels(const Observation& o) {
  return count(o.target_mask);
}

// an empty shelf holding the default 0.07 m cube target at a pose
Scene target_scene(const Camera& camera, const TargetPose& p) {
  Scene s;
  s.model.camera = camera;
  s.model.add_object(ObjectKind::kTarget, box_footprint(0.07, 0.07), 0.07, {200, 30, 30});
  s.state.x = {p.x};
  s.state.z = {p.z};
  s.state.yaw = {p.yaw};
  return s;
}

void add_box(Scene& s, double x, double z, double size_x, double size_z, double height) {
  s.model.add_object(ObjectKind::kCuboid, box_footprint(size_x, size_z), height, {30, 30, 200});
  s.state.x.push_back(x);
  s.state.z.push_back(z);
  s.state.yaw.push_back(0);
}

// Why the reference rejects (or accepts) pose i: the first pixel where the scene rendered with
// the target moved there differs from the observation by more than the tolerance, with what the
// fast oracle sees there.
std::string explain(const Scene& scene, const SilhouetteCache& cache, const Observation& obs,
                    int i) {
  std::ostringstream out;
  const TargetPose p = grid_pose(cache.grid(), scene.model.shelf, cache.target(), i);
  out << "pose " << i << " (x " << p.x << ", z " << p.z << ", yaw " << p.yaw << "):";
  Renderer r(scene.model);
  SceneState st = scene.state;
  const size_t t = static_cast<size_t>(scene.model.target);
  st.x[t] = p.x;
  st.z[t] = p.z;
  st.yaw[t] = p.yaw;
  r.set_state(st);
  Frame moved;
  r.render(moved);
  // the fast oracle's silhouette depth at a pixel (0 outside)
  auto silhouette_depth = [&](int u, int v) -> float {
    const auto& ps = cache.pose(i);
    if (v < ps.rect.v0 || v >= ps.rect.v1) return 0;
    const SilhouetteCache::Span s = cache.spans(i)[v - ps.rect.v0];
    if (u < s.u0 || u >= s.u1) return 0;
    return cache.depths(i)[cache.row_depth_index(i)[v - ps.rect.v0] + (u - s.u0)];
  };
  int shown = 0;
  for (int v = 0; v < obs.height() && shown < 3; ++v)
    for (int u = 0; u < obs.width() && shown < 3; ++u) {
      const size_t k = static_cast<size_t>(v) * obs.width() + u;
      if (std::abs(moved.depth[k] - obs.depth[k]) > kTol) {
        out << " pixel (" << u << ", " << v << ") observed " << obs.depth[k] << " moved "
            << moved.depth[k] << " silhouette " << silhouette_depth(u, v) << " mask "
            << int(obs.target_mask[k]) << " label " << int(obs.labels[k]) << ";";
        ++shown;
      }
    }
  if (shown == 0) out << " the moved render agrees everywhere";
  return out.str();
}

struct Comparison {
  int consistent = 0, disagreements = 0, seen = 0;
  std::string report;
};

// the fast oracle against the reference, pose for pose
Comparison compare_with_reference(const Scene& scene, const PoseGrid& grid) {
  const Observation obs = observe(scene);
  const SilhouetteCache cache(obs.camera, obs.shelf, obs.target, grid);
  const std::vector<uint8_t> fast = consistent_poses(obs, cache);
  const std::vector<uint8_t> ref = reference_consistent_poses(scene, cache);
  Comparison c;
  c.seen = seen_pixels(obs);
  c.consistent = count(ref);
  for (int i = 0; i < grid.size(); ++i)
    if (fast[static_cast<size_t>(i)] != ref[static_cast<size_t>(i)]) {
      if (++c.disagreements <= 5)
        c.report += std::string("fast ") + (fast[i] ? "accepts" : "rejects") + ", reference " +
                    (ref[i] ? "accepts" : "rejects") + " " + explain(scene, cache, obs, i) + "\n";
    }
  return c;
}

// The scene with its target moved to the grid pose nearest its own (any rotation) where it
// overlaps nothing and 10 % .. 90 % of it is seen; *pose = that pose, -1 when there is none.
Scene move_target_partly_visible(const Scene& scene, const PoseGrid& grid, int* pose) {
  const size_t target = static_cast<size_t>(scene.model.target);
  const TargetShape t = scene_target_shape(scene.model);
  std::vector<std::pair<double, int>> by_distance;
  for (int i = 0; i < grid.size(); ++i) {
    const TargetPose p = grid_pose(grid, scene.model.shelf, t, i);
    by_distance.push_back(
        {std::hypot(p.x - scene.state.x[target], p.z - scene.state.z[target]), i});
  }
  std::sort(by_distance.begin(), by_distance.end());
  Renderer renderer(scene.model);
  *pose = -1;
  for (const auto& [distance, i] : by_distance) {
    Scene moved = scene;
    const TargetPose p = grid_pose(grid, scene.model.shelf, t, i);
    moved.state.x[target] = p.x;
    moved.state.z[target] = p.z;
    moved.state.yaw[target] = p.yaw;
    try {
      validate_scene(moved);
    } catch (const Error&) {
      continue;
    }
    renderer.set_state(moved.state);
    Frame f;
    renderer.render(f);
    const double visible = target_visible_fraction(moved.model, moved.state, f);
    if (!(visible > 0.1 && visible < 0.9)) continue;
    *pose = i;
    return moved;
  }
  return scene;
}

// Brute force of the documented rule (occupancy.hpp), over every pixel of the image, from
// full-image renders of the target alone: the fast oracle must agree exactly, also on
// observations no renderer produces (depths within a hair of the tolerance, missing depth,
// partial masks). Float arithmetic, as documented.
struct RuleOracle {
  Camera camera;
  std::vector<std::vector<float>> alone;  // (poses) x (height x width), 0 = not covered

  RuleOracle(const Camera& c, const Shelf& shelf, const TargetShape& target, const PoseGrid& g)
      : camera(c) {
    const PinholeCamera cam(c);
    const std::vector<Vec2> local = box_footprint(target.width, target.depth);
    for (int i = 0; i < g.size(); ++i) {
      const TargetPose p = grid_pose(g, shelf, target, i);
      const std::vector<Vec2> fp = place_footprint({local.data(), local.size()}, p.x, p.z, p.yaw);
      std::vector<float> depth;
      render_prism_depth(cam, make_prism({fp.data(), fp.size()}, target.height),
                         PixelRect{0, 0, c.width, c.height}, depth);
      alone.push_back(std::move(depth));
    }
  }

  std::vector<uint8_t> consistent(const Observation& obs, double tolerance) const {
    const float tol = static_cast<float>(tolerance);
    std::vector<uint8_t> ok(alone.size(), 0);
    for (size_t i = 0; i < alone.size(); ++i) {
      bool good = true;
      for (size_t k = 0; k < alone[i].size() && good; ++k) {
        const float t = alone[i][k], d = obs.depth[k];
        if (obs.target_mask[k])
          good = t > 0 && !(d > 0 && std::abs(t - d) > tol);
        else
          good = !(t > 0 && d > t + tol);
      }
      ok[i] = good;
    }
    return ok;
  }
};

std::string first_difference(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i])
      return "pose " + std::to_string(i) + ": fast " + std::to_string(a[i]) + ", rule " +
             std::to_string(b[i]);
  return "none";
}

// a synthetic observation of the empty shelf's depth (nothing seen as target)
Observation empty_observation(const Camera& camera) {
  Observation o;
  o.camera = camera;
  o.depth = empty_shelf_depth(camera, o.shelf);
  o.labels.assign(o.pixels(), kNoObject);
  o.target_mask.assign(o.pixels(), 0);
  return o;
}

// pixels (index, depth) of a pose's silhouette
std::vector<std::pair<size_t, float>> silhouette(const SilhouetteCache& cache, int i) {
  std::vector<std::pair<size_t, float>> out;
  const auto& ps = cache.pose(i);
  const float* z = cache.depths(i);
  for (int v = ps.rect.v0; v < ps.rect.v1; ++v) {
    const SilhouetteCache::Span s = cache.spans(i)[v - ps.rect.v0];
    for (int u = s.u0; u < s.u1; ++u)
      out.push_back({static_cast<size_t>(v) * cache.camera().width + u, *z++});
  }
  return out;
}

// The fast oracle against RuleOracle on random synthetic observations of a camera: observations
// no renderer produces, with depths within a hair of the tolerance, missing (and, unvalidated,
// NaN) depth, target masks that are parts of silhouettes with noisy depth. Returns how many
// (observation, tolerance) pairs had a consistent pose.
int check_rule_on_synthetic(const Camera& cam, const PoseGrid& grid, int trials, unsigned seed) {
  const Shelf shelf;
  const TargetShape t;
  const SilhouetteCache cache(cam, shelf, t, grid);
  const RuleOracle rule(cam, shelf, t, grid);
  std::mt19937 rng(seed);
  auto uniform = [&](double a, double b) {
    return std::uniform_real_distribution<double>(a, b)(rng);
  };
  auto pick = [&](int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); };
  const int pixels = cam.width * cam.height;
  int nonempty = 0;
  for (int trial = 0; trial < trials; ++trial) {
    Observation obs = empty_observation(cam);
    // "occluders": silhouettes of random poses pushed nearer, or placed at a random pose's depth
    // plus a small offset around the tolerance
    for (int k = 0, n = 1 + pick(12); k < n; ++k) {
      const int i = pick(grid.size());
      const double shift = trial % 3 == 0 ? uniform(-0.3, 0.0) : uniform(-2 * kTol, 2 * kTol);
      for (const auto& [q, z] : silhouette(cache, i))
        obs.depth[q] = std::min(obs.depth[q], static_cast<float>(z + shift));
      // and some pixels exactly at the tolerance boundary of another pose
      const int j = pick(grid.size());
      for (const auto& [q, z] : silhouette(cache, j))
        if (pick(4) == 0) obs.depth[q] = z + static_cast<float>(kTol) * (pick(2) ? 1.0f : 1.0001f);
    }
    // a pose's whole rectangle at a depth a little beyond its nearest silhouette depth (by 0.5 to
    // 2 tolerances): hides it only where the silhouette is deep enough
    for (int k = 0, n = pick(4); k < n; ++k) {
      const int i = pick(grid.size());
      const auto& ps = cache.pose(i);
      if (ps.pixel_count == 0) continue;
      const float z = ps.zmin + static_cast<float>(uniform(0.5, 2.0) * kTol);
      for (int v = ps.rect.v0; v < ps.rect.v1; ++v)
        for (int u = ps.rect.u0; u < ps.rect.u1; ++u)
          obs.depth[static_cast<size_t>(v) * cam.width + u] = z;
    }
    // missing depth, and (consistent_poses does not validate) NaN, which counts as missing
    for (int k = 0, n = pick(200); k < n; ++k) obs.depth[static_cast<size_t>(pick(pixels))] = 0;
    if (trial % 5 == 4)
      for (int k = 0; k < 50; ++k)
        obs.depth[static_cast<size_t>(pick(pixels))] = std::numeric_limits<float>::quiet_NaN();
    // a seen target: part of a pose's silhouette (left, right or all of it), depths at, near or
    // beyond the tolerance, some missing
    if (trial % 2 == 1) {
      const int i = pick(grid.size());
      const int part = pick(3), width = cam.width;
      const double u_cut = uniform(0, width);
      for (const auto& [q, z] : silhouette(cache, i)) {
        const int u = static_cast<int>(q % width);
        if ((part == 1 && u > u_cut) || (part == 2 && u < u_cut)) continue;
        obs.target_mask[q] = 1;
        const int r = pick(20);
        obs.depth[q] = r == 0   ? 0.0f
                       : r == 1 ? z + 2 * static_cast<float>(kTol)
                                : z + static_cast<float>(uniform(-kTol, kTol));
      }
    }
    for (const double tol : {kTol, 0.0, 0.02}) {
      const std::vector<uint8_t> fast = consistent_poses(obs, cache, OccupancyOptions{tol});
      const std::vector<uint8_t> expected = rule.consistent(obs, tol);
      INFO("trial " << trial << " tolerance " << tol << ": " << first_difference(fast, expected));
      CHECK(fast == expected);
      nonempty += count(expected) > 0;
    }
  }
  return nonempty;
}

}  // namespace
