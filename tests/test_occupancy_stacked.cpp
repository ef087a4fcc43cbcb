// The exact occupancy oracle on stacked scenes, seen by the stacked generator's camera (above
// the stacks, pitched down): the fast oracle (consistent_poses, which reads the observation
// only) against the reference (one Embree render of the whole scene per grid pose) on
// hand-made stacked scenes and on generated stacked scenes, and against the brute-force rule on
// synthetic observations of that camera, as tests/test_occupancy.cpp does for the flat world.
#include "laxray/privileged/reference_oracle.hpp"
#include "tests/occupancy_helpers.hpp"

namespace {

// the stacked generator's camera on the small test camera (its intrinsics, the stacked pose)
Camera small_stacked_camera() {
  GeneratorConfig c;
  c.stacked = true;
  c.camera = small_camera();
  return scene_camera(c);
}

// an object resting on object `support` of a scene whose state carries supports
void add_box_on(Scene& s, int support, double x, double z, double size_x, double size_z,
                double height) {
  s.state.support.resize(s.state.x.size(), -1);
  add_box(s, x, z, size_x, size_z, height);
  s.state.support.push_back(support);
}

}  // namespace

TEST_CASE("occupancy stacked: the stacked camera sees the floor to the back wall") {
  // the floor's front edge (z = 0) and its back edge (z = depth) at the centre line project
  // inside the image
  const Camera cam = small_stacked_camera();
  const PinholeCamera pin(cam);
  const Shelf shelf;
  for (const double z : {0.0, shelf.depth}) {
    double u = 0, v = 0;
    const double floor_edge[3] = {0.0, 0.0, z};
    REQUIRE(pin.project(floor_edge, u, v));
    INFO("floor at z " << z << ": pixel (" << u << ", " << v << ")");
    CHECK(v > 0);
    CHECK(v < cam.height);
  }
}

TEST_CASE("occupancy stacked: fast oracle equals the reference on hand-made stacked scenes") {
  const Camera cam = small_stacked_camera();
  const Shelf shelf;
  const TargetShape t;
  SECTION("the target hidden behind a stack, a tall stack beside it") {
    const int truth = (0 * kSmallGrid.nz + 8) * kSmallGrid.nx + 4;  // yaw 0, back, middle
    const TargetPose p = grid_pose(kSmallGrid, shelf, t, truth);
    Scene scene = target_scene(cam, p);
    add_box(scene, p.x, p.z - 0.12, 0.14, 0.08, 0.10);  // in front of the target
    add_box_on(scene, 1, p.x + 0.01, p.z - 0.12, 0.10, 0.06, 0.10);
    add_box_on(scene, 2, p.x, p.z - 0.12, 0.06, 0.05, 0.08);  // three levels
    add_box(scene, 0.17, 0.12, 0.10, 0.10, 0.12);             // a stack to the right
    add_box_on(scene, 4, 0.17, 0.12, 0.08, 0.08, 0.12);
    validate_scene(scene);
    const Comparison cmp = compare_with_reference(scene, kSmallGrid);
    INFO(cmp.report);
    CHECK(cmp.disagreements == 0);
    CHECK(cmp.consistent > 0);
  }
  SECTION("the target partly seen over a low stack, at a grid pose") {
    const int truth = (1 * kSmallGrid.nz + 7) * kSmallGrid.nx + 3;  // yaw pi/4
    const TargetPose p = grid_pose(kSmallGrid, shelf, t, truth);
    Scene scene = target_scene(cam, p);
    add_box(scene, p.x - 0.05, p.z - 0.13, 0.08, 0.06, 0.05);
    add_box_on(scene, 1, p.x - 0.05, p.z - 0.13, 0.05, 0.04, 0.05);
    add_box(scene, -0.16, 0.45, 0.12, 0.12, 0.15);  // a stack at the back left
    add_box_on(scene, 3, -0.16, 0.45, 0.08, 0.08, 0.10);
    validate_scene(scene);
    const Observation obs = observe(scene);
    const int seen = seen_pixels(obs), alone = target_alone_pixels(scene.model, scene.state);
    INFO("seen " << seen << " of " << alone);
    REQUIRE(seen > 0);
    const Comparison cmp = compare_with_reference(scene, kSmallGrid);
    INFO(cmp.report);
    CHECK(cmp.disagreements == 0);
    const SilhouetteCache cache(cam, shelf, t, kSmallGrid);
    CHECK(consistent_poses(obs, cache)[static_cast<size_t>(truth)] == 1);
  }
}

TEST_CASE("occupancy stacked: fast oracle equals the reference on generated stacked scenes") {
  // 6 .. 14 occluders, 40 % of them on others, target hidden, the small stacked camera
  int scenes = 0, total_consistent = 0;
  for (int occluders = 6; occluders <= 14; occluders += 2)
    for (uint64_t k = 0; k < 2; ++k) {
      GeneratorConfig c;
      c.stacked = true;
      c.camera = small_camera();
      c.occluders = occluders;
      const Scene scene = generate_scene(c, 500 + 31 * k + occluders);
      REQUIRE(is_stacked(scene.state));
      const Comparison cmp = compare_with_reference(scene, kSmallGrid);
      INFO("occluders " << occluders << " seed " << k << ": " << cmp.report);
      CHECK(cmp.disagreements == 0);
      CHECK(cmp.seen == 0);
      ++scenes;
      total_consistent += cmp.consistent;
    }
  CHECK(scenes == 10);
  CHECK(total_consistent > 0);
  {
    // partly seen targets: the target moved to a grid pose where 10 % .. 90 % of it is seen
    int partial = 0;
    for (int occluders = 6; occluders <= 12; occluders += 3) {
      GeneratorConfig c;
      c.stacked = true;
      c.camera = small_camera();
      c.occluders = occluders;
      int pose = -1;
      const Scene moved =
          move_target_partly_visible(generate_scene(c, 900 + occluders), kSmallGrid, &pose);
      if (pose < 0) continue;
      const Comparison cmp = compare_with_reference(moved, kSmallGrid);
      INFO("moved to pose " << pose << ", occluders " << occluders << ": " << cmp.report);
      CHECK(cmp.disagreements == 0);
      CHECK(cmp.consistent >= 1);
      ++partial;
    }
    CHECK(partial >= 2);
  }
}

TEST_CASE("occupancy stacked: fast oracle equals the reference at 256 x 256 on the full grid") {
  GeneratorConfig c;
  c.stacked = true;
  c.occluders = 12;
  const Comparison cmp = compare_with_reference(generate_scene(c, 21), PoseGrid{});
  INFO(cmp.report);
  CHECK(cmp.disagreements == 0);
  CHECK(cmp.consistent > 0);
}

TEST_CASE("occupancy stacked: fast oracle follows the documented rule from the stacked camera") {
  CHECK(check_rule_on_synthetic(small_stacked_camera(), kSmallGrid, 30, 4242) > 0);
}
