// The exact occupancy oracle (paper §IV-A): the fast oracle (consistent_poses) against the
// reference (one Embree render of the whole scene per grid pose) on generated and hand-placed
// scenes, against a brute-force evaluation of the documented rule on synthetic observations
// (noise near the tolerance, missing depth, partial masks), the distribution's properties, bad
// input and the `laxray occupancy` command.
//
// Most scenes use a 128 x 128 camera (fx, fy, cx, cy halved) and a 9 x 11 x 4 grid so that the
// reference (one full render per pose) stays fast; two scenes use the paper's 256 x 256 camera
// and 17 x 22 x 8 grid.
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

#include "engine/camera.hpp"
#include "engine/error.hpp"
#include "engine/generator.hpp"
#include "engine/observe.hpp"
#include "engine/renderer.hpp"
#include "engine/scene.hpp"
#include "engine/scene_io.hpp"
#include "policies/distribution.hpp"
#include "policies/occupancy.hpp"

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

}  // namespace

TEST_CASE("occupancy: grid poses span the documented ranges") {
  const Shelf shelf;
  const TargetShape t;
  const PoseGrid g;
  REQUIRE(g.size() == 2992);
  const double r = 0.5 * std::sqrt(t.width * t.width + t.depth * t.depth);
  const TargetPose first = grid_pose(g, shelf, t, 0);
  CHECK(first.x == Approx(-shelf.width / 2 + r).epsilon(1e-12));
  CHECK(first.z == Approx(r).epsilon(1e-12));
  CHECK(first.yaw == 0);
  const TargetPose last = grid_pose(g, shelf, t, g.size() - 1);
  CHECK(last.x == Approx(shelf.width / 2 - r).epsilon(1e-12));
  CHECK(last.z == Approx(shelf.depth - r).epsilon(1e-12));
  CHECK(last.yaw == Approx(7 * M_PI / 8).epsilon(1e-12));
  // index = (rot * nz + iz) * nx + ix
  const TargetPose p = grid_pose(g, shelf, t, (3 * g.nz + 5) * g.nx + 2);
  CHECK(p.x ==
        Approx(-shelf.width / 2 + r + 2 * (shelf.width - 2 * r) / (g.nx - 1)).epsilon(1e-12));
  CHECK(p.z == Approx(r + 5 * (shelf.depth - 2 * r) / (g.nz - 1)).epsilon(1e-12));
  CHECK(p.yaw == Approx(3 * M_PI / 8).epsilon(1e-12));
}

TEST_CASE("occupancy: silhouette cache rows describe the target rendered alone") {
  const Camera cam = small_camera();
  const Shelf shelf;
  const TargetShape t;
  const SilhouetteCache cache(cam, shelf, t, kSmallGrid);
  const RuleOracle alone(cam, shelf, t, kSmallGrid);
  const PixelRect band = cache.band();
  for (int i = 0; i < kSmallGrid.size(); ++i) {
    const auto& ps = cache.pose(i);
    INFO("pose " << i);
    CHECK(ps.rect.u0 >= band.u0);
    CHECK(ps.rect.u1 <= band.u1);
    CHECK(ps.rect.v0 >= band.v0);
    CHECK(ps.rect.v1 <= band.v1);
    CHECK(ps.rect.v1 - ps.rect.v0 <= cache.max_rect_height());
    // exactly the covered pixels of the full-image render, with their depths
    std::vector<float> img(static_cast<size_t>(cam.width) * cam.height, 0.0f);
    uint32_t pixels = 0;
    for (const auto& [k, z] : silhouette(cache, i)) {
      img[k] = z;
      ++pixels;
    }
    CHECK(pixels == ps.pixel_count);
    CHECK(img == alone.alone[static_cast<size_t>(i)]);
    for (int r = 0; r < ps.rect.v1 - ps.rect.v0; ++r) {
      const SilhouetteCache::Span s = cache.spans(i)[r];
      CHECK(s.u1 - s.u0 <= cache.max_span_width());
      if (s.u0 >= s.u1) continue;
      CHECK(cache.row_zmin(i)[r] >= ps.zmin);
      CHECK(cache.row_zmax(i)[r] <= ps.zmax);
      CHECK(cache.row_zmin(i)[r] <= cache.row_zmax(i)[r]);
    }
  }
}

TEST_CASE("occupancy: fast oracle equals the reference on generated scenes (hidden target)") {
  // 2 .. 10 occluders, target fully hidden, 128 x 128 camera, 9 x 11 x 4 grid
  int scenes = 0, total_consistent = 0;
  for (int occluders = 2; occluders <= 10; ++occluders)
    for (int k = 0; k < (occluders == 4 || occluders == 8 ? 3 : 2); ++k) {
      GeneratorConfig c;
      c.camera = small_camera();
      c.occluders = occluders;
      const Scene scene = generate_scene(c, 100 + 17 * k + occluders);
      const Comparison cmp = compare_with_reference(scene, kSmallGrid);
      INFO("occluders " << occluders << " seed " << k << ": " << cmp.report);
      CHECK(cmp.disagreements == 0);
      CHECK(cmp.seen == 0);
      ++scenes;
      total_consistent += cmp.consistent;
    }
  CHECK(scenes >= 20);
  CHECK(total_consistent > 0);
}

TEST_CASE("occupancy: fast oracle equals the reference on partially visible targets") {
  // generated scenes whose target may be seen (the true pose is off the grid, so a seen target
  // mostly rules out every pose), then the same scenes with the target moved to the nearest
  // free grid pose where it is partly seen (the true pose is then a candidate)
  const Shelf shelf;
  const TargetShape t;
  int partial = 0;
  for (int occluders = 2; occluders <= 10; ++occluders) {
    GeneratorConfig c;
    c.camera = small_camera();
    c.occluders = occluders;
    c.max_visible_fraction = 1.0;
    c.view_cone_probability = 0.8;
    const Scene generated = generate_scene(c, 300 + occluders);
    {
      const Comparison cmp = compare_with_reference(generated, kSmallGrid);
      INFO("occluders " << occluders << ": " << cmp.report);
      CHECK(cmp.disagreements == 0);
    }
    // the same scene with the target moved to a grid pose where it is partly seen
    int pose = -1;
    const Scene moved = move_target_partly_visible(generated, kSmallGrid, &pose);
    if (pose < 0) continue;
    const Comparison cmp = compare_with_reference(moved, kSmallGrid);
    INFO("moved to pose " << pose << ", occluders " << occluders << ": " << cmp.report);
    CHECK(cmp.disagreements == 0);
    CHECK(cmp.consistent >= 1);  // at least the true pose
    ++partial;
  }
  CHECK(partial >= 6);

  // hand-placed: the target exactly at a grid pose, half hidden behind a box to its left (as the
  // camera sees it); a wide box further right hides nothing of it
  const Camera cam = small_camera();
  const int truth = (1 * kSmallGrid.nz + 6) * kSmallGrid.nx + 4;  // yaw pi/4, middle
  const TargetPose p = grid_pose(kSmallGrid, shelf, t, truth);
  Scene scene = target_scene(cam, p);
  add_box(scene, p.x - 0.04, p.z - 0.12, 0.06, 0.03, 0.12);
  add_box(scene, 0.18, 0.10, 0.08, 0.05, 0.15);
  validate_scene(scene);
  const Observation obs = observe(scene);
  const int seen = seen_pixels(obs), alone = target_alone_pixels(scene.model, scene.state);
  INFO("seen " << seen << " of " << alone);
  REQUIRE(seen > 0);
  REQUIRE(seen < alone);
  const Comparison cmp = compare_with_reference(scene, kSmallGrid);
  INFO(cmp.report);
  CHECK(cmp.disagreements == 0);
  const SilhouetteCache cache(cam, shelf, t, kSmallGrid);
  const std::vector<uint8_t> fast = consistent_poses(obs, cache);
  CHECK(fast[static_cast<size_t>(truth)] == 1);
  CHECK(count(fast) < kSmallGrid.size() / 10);
}

TEST_CASE("occupancy: fast oracle equals the reference at 256 x 256 on the 17 x 22 x 8 grid") {
  {
    GeneratorConfig c;
    c.occluders = 6;
    const Comparison cmp = compare_with_reference(generate_scene(c, 11), PoseGrid{});
    INFO(cmp.report);
    CHECK(cmp.disagreements == 0);
    CHECK(cmp.consistent > 0);
  }
  {
    // a partly seen target exactly at a grid pose
    GeneratorConfig c;
    c.occluders = 5;
    c.max_visible_fraction = 1.0;
    c.view_cone_probability = 0.8;
    int pose = -1;
    const Scene scene = move_target_partly_visible(generate_scene(c, 12), PoseGrid{}, &pose);
    REQUIRE(pose >= 0);
    const Comparison cmp = compare_with_reference(scene, PoseGrid{});
    INFO("pose " << pose << ": " << cmp.report);
    CHECK(cmp.disagreements == 0);
    CHECK(cmp.seen > 0);
    CHECK(cmp.consistent >= 1);
  }
}

TEST_CASE("occupancy: a fully visible target is consistent only with poses that look the same") {
  const Camera cam = small_camera();
  const Shelf shelf;
  const TargetShape t;
  const PoseGrid grid{9, 11, 8};
  const SilhouetteCache cache(cam, shelf, t, grid);
  const RuleOracle alone(cam, shelf, t, grid);
  const float tol = static_cast<float>(kTol);
  for (const int truth : {(2 * grid.nz + 7) * grid.nx + 4, (5 * grid.nz + 10) * grid.nx + 8}) {
    const Scene scene = target_scene(cam, grid_pose(grid, shelf, t, truth));
    const Observation obs = observe(scene);
    REQUIRE(seen_pixels(obs) == target_alone_pixels(scene.model, scene.state));
    // the poses whose target-alone depth image equals the true one within the tolerance
    const std::vector<float>& mine = alone.alone[static_cast<size_t>(truth)];
    std::vector<uint8_t> expected(static_cast<size_t>(grid.size()), 0);
    for (int j = 0; j < grid.size(); ++j) {
      const std::vector<float>& other = alone.alone[static_cast<size_t>(j)];
      bool same = true;
      for (size_t k = 0; k < mine.size() && same; ++k)
        same = (mine[k] > 0) == (other[k] > 0) && std::abs(mine[k] - other[k]) <= tol;
      expected[static_cast<size_t>(j)] = same;
    }
    const std::vector<uint8_t> fast = consistent_poses(obs, cache);
    INFO("true pose " << truth << ": " << first_difference(fast, expected));
    CHECK(fast == expected);
    CHECK(reference_consistent_poses(scene, cache) == expected);
    // the cube turned by a quarter turn (rotation k + 4 of 8) looks identical
    const int ix = truth % grid.nx, iz = (truth / grid.nx) % grid.nz,
              k = truth / (grid.nx * grid.nz);
    CHECK(fast[static_cast<size_t>(truth)] == 1);
    CHECK(fast[static_cast<size_t>((((k + 4) % 8) * grid.nz + iz) * grid.nx + ix)] == 1);
    CHECK(count(fast) == 2);
    const Occupancy occ = compute_occupancy(obs, cache);
    CHECK(occ.consistent_poses == 2);
    // the distribution is the target's own silhouette, uniform
    const double each = 1.0 / seen_pixels(obs);
    for (size_t q = 0; q < obs.pixels(); ++q)
      CHECK(occ.p2d[q] == Approx(obs.target_mask[q] ? each : 0.0).margin(1e-15));
  }
}

TEST_CASE("occupancy: every pose is consistent behind a wall of boxes") {
  const Camera cam = small_camera();
  const Shelf shelf;
  const TargetShape t;
  const PoseGrid grid{9, 11, 8};
  Scene scene = target_scene(cam, grid_pose(grid, shelf, t, (5 * grid.nz + 5) * grid.nx + 4));
  // five tall 0.1 m wide boxes side by side across the whole front opening
  for (int b = 0; b < 5; ++b) add_box(scene, -0.2 + 0.1 * b, 0.01, 0.1, 0.02, 0.35);
  validate_scene(scene);
  const Observation obs = observe(scene);
  REQUIRE(seen_pixels(obs) == 0);
  const SilhouetteCache cache(cam, shelf, t, grid);
  const std::vector<uint8_t> fast = consistent_poses(obs, cache);
  CHECK(count(fast) == grid.size());
  CHECK(count(reference_consistent_poses(scene, cache)) == grid.size());
  const Occupancy occ = compute_occupancy(obs, cache);
  CHECK(occ.consistent_poses == grid.size());
  // all of it on the wall
  for (size_t q = 0; q < obs.pixels(); ++q)
    if (occ.p2d[q] > 0) CHECK(obs.labels[q] != kNoObject);
}

TEST_CASE("occupancy: a hidden target's distribution lies on occluder pixels") {
  int scenes = 0;
  for (int occluders = 2; occluders <= 10; occluders += 2) {
    GeneratorConfig c;
    c.camera = small_camera();
    c.occluders = occluders;
    const Scene scene = generate_scene(c, 700 + occluders);
    const Observation obs = observe(scene);
    REQUIRE(seen_pixels(obs) == 0);
    const SilhouetteCache cache(obs.camera, obs.shelf, obs.target, PoseGrid{});
    const Occupancy occ = compute_occupancy(obs, cache);
    if (occ.consistent_poses == 0) continue;
    ++scenes;
    // Every silhouette pixel of a consistent pose shows an occluder in front of the target, or
    // (a tie within the tolerance) a surface at most the tolerance behind the target: the floor
    // just below its bottom edge, a wall it touches.
    std::vector<uint8_t> tie(obs.pixels(), 0);
    for (int i = 0; i < cache.grid().size(); ++i) {
      if (!occ.consistent[static_cast<size_t>(i)]) continue;
      for (const auto& [k, z] : silhouette(cache, i)) {
        if (obs.labels[k] != kNoObject) continue;
        INFO("pose " << i << " pixel " << k % obs.width() << ", " << k / obs.width() << " depth "
                     << obs.depth[k] << " target " << z);
        CHECK(std::abs(obs.depth[k] - z) <= static_cast<float>(kTol));
        tie[k] = 1;
      }
    }
    double on_occluders = 0, on_ties = 0, total = 0;
    for (size_t q = 0; q < obs.pixels(); ++q) {
      CHECK(occ.p2d[q] >= 0);
      total += occ.p2d[q];
      if (occ.p2d[q] > 0) {
        CHECK((obs.labels[q] != kNoObject || tie[q]));
        (obs.labels[q] != kNoObject ? on_occluders : on_ties) += occ.p2d[q];
      }
    }
    CHECK(total == Approx(1).margin(1e-9));
    INFO("mass on tie pixels " << on_ties);
    CHECK(on_ties < 0.02);
    CHECK(on_occluders > 0.98);
  }
  CHECK(scenes >= 3);
}

TEST_CASE("occupancy: the distribution of the consistent poses") {
  GeneratorConfig c;
  c.camera = small_camera();
  c.occluders = 5;
  const Scene scene = generate_scene(c, 42);
  const Observation obs = observe(scene);
  const SilhouetteCache cache(obs.camera, obs.shelf, obs.target, PoseGrid{});
  const Occupancy occ = compute_occupancy(obs, cache);
  const std::vector<uint8_t> ok = consistent_poses(obs, cache);
  REQUIRE(occ.consistent == ok);
  REQUIRE(occ.consistent_poses == count(ok));
  REQUIRE(occ.consistent_poses > 0);
  CHECK(occ.total_poses == cache.grid().size());
  CHECK(occ.width == 128);
  CHECK(occ.height == 128);
  // p2d = normalised sum of the consistent silhouettes, brute force
  std::vector<double> sum(obs.pixels(), 0.0);
  double total = 0;
  for (int i = 0; i < cache.grid().size(); ++i)
    if (ok[static_cast<size_t>(i)])
      for (const auto& kz : silhouette(cache, i)) {
        sum[kz.first] += 1;
        total += 1;
      }
  REQUIRE(occ.p2d.size() == obs.pixels());
  double s2 = 0;
  for (size_t q = 0; q < obs.pixels(); ++q) {
    CHECK(occ.p2d[q] == sum[q] / total);
    s2 += occ.p2d[q];
  }
  CHECK(s2 == Approx(1).margin(1e-9));
  // P(x) is the column sum, exactly as collapse_columns computes it; entropy of P(x)
  CHECK(occ.p1d == collapse_columns(occ.p2d, occ.width, occ.height));
  double s1 = 0;
  for (double p : occ.p1d) {
    CHECK(p >= 0);
    s1 += p;
  }
  CHECK(s1 == Approx(1).margin(1e-9));
  CHECK(occ.entropy == entropy(occ.p1d));
  CHECK(occ.entropy > 0);

  // no consistent pose: falls back to every pose, reports 0
  const Occupancy none = occupancy_from_poses(cache, std::vector<uint8_t>(ok.size(), 0));
  CHECK(none.consistent_poses == 0);
  const Occupancy all = occupancy_from_poses(cache, std::vector<uint8_t>(ok.size(), 1));
  CHECK(all.consistent_poses == cache.grid().size());
  CHECK(none.p2d == all.p2d);
  CHECK(none.p1d == all.p1d);
  CHECK_THROWS_AS(occupancy_from_poses(cache, std::vector<uint8_t>(3, 1)), Error);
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

TEST_CASE("occupancy: fast oracle follows the documented rule on synthetic observations") {
  CHECK(check_rule_on_synthetic(small_camera(), kSmallGrid, 60, 5) > 20);
}

TEST_CASE("occupancy: fast oracle equals the reference for narrow and turned cameras") {
  for (int variant = 0; variant < 2; ++variant) {
    Camera cam = small_camera();
    if (variant == 0) {
      cam.fx = cam.fy = 300;  // narrow: poses near the walls are off the image or cut by it
    } else {
      cam.yaw_deg = 12;
      cam.pitch_deg = 15;
      cam.position = {0.05, 0.25, -0.40};
    }
    INFO("camera variant " << variant);
    if (variant == 0) {
      // some poses project onto no pixel at all
      const SilhouetteCache cache(cam, Shelf{}, TargetShape{}, kSmallGrid);
      int off = 0;
      for (int i = 0; i < kSmallGrid.size(); ++i) off += cache.pose(i).pixel_count == 0;
      CHECK(off > 0);
    }
    CHECK(check_rule_on_synthetic(cam, kSmallGrid, 15, 20 + variant) > 5);
    GeneratorConfig c;
    c.camera = cam;
    c.occluders = 5;
    c.max_visible_fraction = 1.0;
    c.view_cone_probability = 0.8;
    const Scene scene = generate_scene(c, 900 + variant);
    const Comparison cmp = compare_with_reference(scene, kSmallGrid);
    INFO(cmp.report);
    CHECK(cmp.disagreements == 0);
    int pose = -1;
    const Scene moved = move_target_partly_visible(scene, kSmallGrid, &pose);
    if (pose >= 0) {
      const Comparison m = compare_with_reference(moved, kSmallGrid);
      INFO("moved to pose " << pose << ": " << m.report);
      CHECK(m.disagreements == 0);
      CHECK(m.consistent >= 1);
    }
  }
}

TEST_CASE("occupancy: missing depth hides the target and only needs coverage on target pixels") {
  const Camera cam = small_camera();
  const Shelf shelf;
  const TargetShape t;
  const SilhouetteCache cache(cam, shelf, t, kSmallGrid);
  const int i = (2 * kSmallGrid.nz + 5) * kSmallGrid.nx + 4;

  // the empty shelf: every pose would be seen, none is consistent
  Observation obs = empty_observation(cam);
  CHECK(count(consistent_poses(obs, cache)) == 0);
  // no depth over pose i's silhouette: the sensor saw nothing there, the target may hide there.
  // Consistent: exactly the poses whose silhouettes lie inside that hole
  std::vector<uint8_t> hole(obs.pixels(), 0);
  for (const auto& kz : silhouette(cache, i)) {
    obs.depth[kz.first] = 0;
    hole[kz.first] = 1;
  }
  // (outside the hole the shelf is behind the target: hidden only within the tolerance, as the
  // floor just below a silhouette's bottom edge can be)
  const float tol = static_cast<float>(kTol);
  std::vector<uint8_t> expected(static_cast<size_t>(kSmallGrid.size()), 0);
  int in_hole = 0;
  for (int j = 0; j < kSmallGrid.size(); ++j) {
    bool inside = true, strictly = true;
    for (const auto& [q, z] : silhouette(cache, j)) {
      inside = inside && (hole[q] || obs.depth[q] <= z + tol);
      strictly = strictly && hole[q];
    }
    expected[static_cast<size_t>(j)] = inside;
    in_hole += strictly;
  }
  CHECK(in_hole >= 1);
  const std::vector<uint8_t> holes = consistent_poses(obs, cache);
  CHECK(holes[static_cast<size_t>(i)] == 1);
  CHECK(holes == expected);
  // one pixel of the hole back: pose i is seen there again
  const auto sil = silhouette(cache, i);
  const size_t middle = sil[sil.size() / 2].first;
  obs.depth[middle] = empty_shelf_depth(cam, shelf)[middle];
  CHECK(consistent_poses(obs, cache)[static_cast<size_t>(i)] == 0);

  // target seen at pose i with every target pixel's depth missing: coverage alone decides
  Observation seen = empty_observation(cam);
  for (const auto& kz : sil) {
    seen.target_mask[kz.first] = 1;
    seen.depth[kz.first] = 0;
  }
  const std::vector<uint8_t> cover = consistent_poses(seen, cache);
  CHECK(cover[static_cast<size_t>(i)] == 1);
  for (int j = 0; j < kSmallGrid.size(); ++j) {
    // consistent iff j covers every seen pixel and shows nothing of itself beyond them
    bool covers = true, beyond = false;
    std::vector<uint8_t> mine(seen.pixels(), 0);
    for (const auto& [q, z] : silhouette(cache, j)) {
      mine[q] = 1;
      beyond = beyond || (!seen.target_mask[q] && seen.depth[q] > z + tol);
    }
    for (const auto& kz : sil) covers = covers && mine[kz.first];
    INFO("pose " << j);
    CHECK(cover[static_cast<size_t>(j)] == (covers && !beyond));
  }
  // with the true depths, a target pixel too far from the silhouette's depth rejects
  for (const auto& [q, z] : sil) seen.depth[q] = z;
  CHECK(consistent_poses(seen, cache)[static_cast<size_t>(i)] == 1);
  seen.depth[middle] += 2 * static_cast<float>(kTol);
  CHECK(consistent_poses(seen, cache)[static_cast<size_t>(i)] == 0);
  // a seen pixel that no pose covers (outside every silhouette): nothing is consistent
  Observation stray = empty_observation(cam);
  for (const auto& kz : silhouette(cache, i)) stray.depth[kz.first] = 0;
  stray.target_mask[0] = 1;
  CHECK(count(consistent_poses(stray, cache)) == 0);
  const Occupancy occ = compute_occupancy(stray, cache);
  CHECK(occ.consistent_poses == 0);  // the documented fallback: every pose
  double total = 0;
  for (double p : occ.p2d) total += p;
  CHECK(total == Approx(1).margin(1e-9));
}

TEST_CASE("occupancy: every seen target pixel must be covered") {
  const Camera cam = small_camera();
  const SilhouetteCache cache(cam, Shelf{}, TargetShape{}, kSmallGrid);
  const int i = (1 * kSmallGrid.nz + 4) * kSmallGrid.nx + 3;  // turned by pi/4: a diamond
  const auto& ps = cache.pose(i);
  // the target seen exactly as pose i shows it
  Observation obs = empty_observation(cam);
  for (const auto& [q, z] : silhouette(cache, i)) {
    obs.target_mask[q] = 1;
    obs.depth[q] = z;
  }
  CHECK(consistent_poses(obs, cache)[static_cast<size_t>(i)] == 1);
  // one more seen pixel anywhere in its rectangle outside the silhouette (the seen pixels'
  // bounding box stays inside the rectangle): pose i no longer explains it, with or without a
  // depth there
  const std::vector<float> shelf_depth = empty_shelf_depth(cam, Shelf{});
  int tried = 0;
  for (int v = ps.rect.v0; v < ps.rect.v1; ++v)
    for (int u = ps.rect.u0; u < ps.rect.u1; ++u) {
      const size_t q = static_cast<size_t>(v) * cam.width + u;
      if (obs.target_mask[q]) continue;
      ++tried;
      obs.target_mask[q] = 1;
      INFO("extra seen pixel " << u << ", " << v);
      CHECK(consistent_poses(obs, cache)[static_cast<size_t>(i)] == 0);
      obs.depth[q] = 0;
      CHECK(consistent_poses(obs, cache)[static_cast<size_t>(i)] == 0);
      obs.target_mask[q] = 0;
      obs.depth[q] = shelf_depth[q];
    }
  CHECK(tried > 10);
  CHECK(consistent_poses(obs, cache)[static_cast<size_t>(i)] == 1);
}

TEST_CASE("occupancy: bad input is a clear error") {
  const Camera cam = small_camera();
  const Shelf shelf;
  const TargetShape t;
  const SilhouetteCache cache(cam, shelf, t, kSmallGrid);
  const Observation good = empty_observation(cam);
  REQUIRE_NOTHROW(compute_occupancy(good, cache));
  using Catch::Matchers::Contains;

  Observation o = good;
  o.depth.pop_back();
  CHECK_THROWS_WITH(compute_occupancy(o, cache), Contains("camera's image size"));
  CHECK_THROWS_WITH(consistent_poses(o, cache), Contains("camera's image size"));
  o = good;
  o.labels.resize(10);
  CHECK_THROWS_WITH(compute_occupancy(o, cache), Contains("camera's image size"));
  o = good;
  o.target_mask.push_back(0);
  CHECK_THROWS_WITH(compute_occupancy(o, cache), Contains("camera's image size"));
  CHECK_THROWS_WITH(consistent_poses(o, cache), Contains("camera's image size"));

  for (const float bad :
       {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), -0.5f}) {
    o = good;
    o.depth[5 * 128 + 7] = bad;
    INFO("depth " << bad);
    CHECK_THROWS_WITH(compute_occupancy(o, cache),
                      Contains("NaN, infinite or negative") && Contains("(7, 5)"));
  }
  o = good;
  o.depth.back() = -0.0f;  // not negative
  CHECK_NOTHROW(compute_occupancy(o, cache));

  o = good;
  o.target.width = 0;
  CHECK_THROWS_WITH(compute_occupancy(o, cache), Contains("target shape"));
  o = good;
  o.target.height = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(compute_occupancy(o, cache), Contains("target shape"));
  CHECK_THROWS_WITH(SilhouetteCache(cam, shelf, TargetShape{0, 0.07, 0.07}, kSmallGrid),
                    Contains("target shape"));
  CHECK_THROWS_WITH(SilhouetteCache(cam, shelf, TargetShape{0.07, 0.07, -1}, kSmallGrid),
                    Contains("target shape"));
  CHECK_THROWS_WITH(SilhouetteCache(cam, shelf, TargetShape{0.6, 0.6, 0.07}, kSmallGrid),
                    Contains("does not fit"));
  CHECK_THROWS_WITH(SilhouetteCache(cam, shelf, t, PoseGrid{0, 11, 4}), Contains("pose grid"));
  CHECK_THROWS_WITH(SilhouetteCache(cam, shelf, t, PoseGrid{1000, 1000, 1000}),
                    Contains("pose grid"));

  // an observation of another camera or target than the cache's
  o = empty_observation(Camera{});
  CHECK_THROWS_WITH(compute_occupancy(o, cache), Contains("silhouette cache"));
  CHECK_THROWS_WITH(consistent_poses(o, cache), Contains("silhouette cache"));
  o = good;
  o.target.height = 0.08;
  CHECK_THROWS_WITH(compute_occupancy(o, cache), Contains("silhouette cache"));
  CHECK_THROWS_WITH(compute_occupancy(good, cache, OccupancyOptions{-1}), Contains("tolerance"));
}

TEST_CASE("occupancy: laxray occupancy writes occupancy.json and occupancy.png") {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("laxray_occupancy_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  GeneratorConfig c;
  c.camera = small_camera();
  c.occluders = 4;
  const Scene scene = generate_scene(c, 9);
  const std::string scene_file = (dir / "scene.json").string();
  write_scene_file(scene, scene_file);

  auto run = [&](const std::string& out, const std::string& extra) {
    const std::string cmd = std::string(LAXRAY_CLI) + " occupancy " + scene_file + " --out " +
                            (dir / out).string() + extra + " > " + (dir / (out + ".log")).string() +
                            " 2>&1";
    return std::system(cmd.c_str());
  };
  auto read = [&](const std::string& out) {
    std::ifstream in(dir / out / "occupancy.json");
    REQUIRE(in.good());
    return nlohmann::json::parse(in);
  };
  REQUIRE(run("fast", "") == 0);
  REQUIRE(run("reference", " --reference") == 0);
  const nlohmann::json fast = read("fast"), ref = read("reference");
  for (const char* key :
       {"width", "height", "total_poses", "consistent_poses", "p1d", "p2d", "entropy"})
    CHECK(fast.contains(key));
  const int w = fast["width"], h = fast["height"];
  CHECK(w == 128);
  CHECK(h == 128);
  CHECK(fast["total_poses"] == 2992);
  REQUIRE(fast["p1d"].size() == static_cast<size_t>(w));
  double s1 = 0, s2 = 0;
  for (double p : fast["p1d"]) s1 += p;
  CHECK(s1 == Approx(1).margin(1e-9));
  REQUIRE(fast["p2d"].size() == static_cast<size_t>(h));
  for (const auto& row : fast["p2d"]) {
    REQUIRE(row.size() == static_cast<size_t>(w));
    for (double p : row) s2 += p;
  }
  CHECK(s2 == Approx(1).margin(1e-9));
  CHECK(fast["entropy"].is_number());
  CHECK(fast["consistent_poses"].get<int>() > 0);
  CHECK(ref["consistent_poses"] == fast["consistent_poses"]);
  CHECK(ref["p1d"] == fast["p1d"]);
  // the same as in-process
  const Observation obs = observe(scene);
  const Occupancy occ =
      compute_occupancy(obs, SilhouetteCache(obs.camera, obs.shelf, obs.target, PoseGrid{}));
  CHECK(fast["consistent_poses"] == occ.consistent_poses);
  CHECK(fast["entropy"].get<double>() == Approx(occ.entropy).epsilon(1e-12));
  // a PNG
  for (const char* out : {"fast", "reference"}) {
    std::ifstream png(dir / out / "occupancy.png", std::ios::binary);
    char sig[8] = {};
    png.read(sig, 8);
    CHECK(png.good());
    CHECK(std::string(sig + 1, 3) == "PNG");
  }
  // a missing scene file fails with a message, not a crash
  CHECK(std::system((std::string(LAXRAY_CLI) + " occupancy " + (dir / "none.json").string() +
                     " --out " + (dir / "x").string() + " > /dev/null 2>&1")
                        .c_str()) != 0);
  fs::remove_all(dir);
}
