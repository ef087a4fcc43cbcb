// The exact occupancy oracle (paper §IV-A): the fast oracle (consistent_poses) against the
// reference (one Embree render of the whole scene per grid pose) on generated and hand-placed
// scenes, against a brute-force evaluation of the documented rule on synthetic observations
// (noise near the tolerance, missing depth, partial masks), the distribution's properties, bad
// input and the `laxray occupancy` command.
//
// Most scenes use a 128 x 128 camera (fx, fy, cx, cy halved) and a 9 x 11 x 4 grid so that the
// reference (one full render per pose) stays fast; two scenes use the paper's 256 x 256 camera
// and 17 x 22 x 8 grid.
#include "laxray/privileged/reference_oracle.hpp"
#include "tests/occupancy_helpers.hpp"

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

TEST_CASE("occupancy: fast oracle follows the documented rule on synthetic observations") {
  CHECK(check_rule_on_synthetic(small_camera(), kSmallGrid, 60, 5) > 20);
}
