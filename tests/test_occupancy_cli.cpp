// The exact occupancy oracle, continued: other cameras, missing depth, target coverage, bad
// input and the `laxray occupancy` command (see test_occupancy.cpp).
#include "tests/occupancy_helpers.hpp"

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
