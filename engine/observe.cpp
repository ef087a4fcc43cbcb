#include "engine/observe.hpp"

#include <cmath>

#include "engine/error.hpp"

namespace laxray {

TargetShape scene_target_shape(const SceneModel& m) {
  const PolygonView fp = m.local_footprint(static_cast<size_t>(m.target));
  const Box2 b = polygon_bounds(fp);
  // the robot's target model is a cuboid centred on its pose
  if (fp.n != 4 || std::abs(b.min_x + b.max_x) > 1e-9 || std::abs(b.min_z + b.max_z) > 1e-9 ||
      std::abs(polygon_area(fp) - (b.max_x - b.min_x) * (b.max_z - b.min_z)) > 1e-12)
    throw Error("the target must be an axis-aligned cuboid footprint centred on its pose");
  return {b.max_x - b.min_x, b.max_z - b.min_z, m.height[static_cast<size_t>(m.target)]};
}

Observation make_observation(const SceneModel& m, const Frame& f) {
  Observation obs;
  obs.camera = m.camera;
  obs.shelf = m.shelf;
  obs.target = scene_target_shape(m);
  obs.blade_thickness = m.blade_thickness;
  obs.depth = f.depth;
  obs.labels.assign(f.seg.size(), kNoObject);
  obs.target_mask.assign(f.seg.size(), 0);
  const uint8_t target = seg_id_of_object(m.target);
  for (size_t p = 0; p < f.seg.size(); ++p) {
    if (f.seg[p] == target)
      obs.target_mask[p] = 1;
    else if (f.seg[p] >= kSegObjectBase)
      obs.labels[p] = f.seg[p];
  }
  return obs;
}

std::vector<uint8_t> reference_consistent_poses(const Scene& scene, const SilhouetteCache& cache,
                                                const OccupancyOptions& options) {
  Renderer renderer(scene.model);
  renderer.set_state(scene.state);
  Frame observed, moved;
  renderer.render(observed);
  const int n = cache.grid().size();
  std::vector<uint8_t> ok(static_cast<size_t>(n), 0);
  SceneState state = scene.state;
  const size_t t = static_cast<size_t>(scene.model.target);
  for (int i = 0; i < n; ++i) {
    const TargetPose p = grid_pose(cache.grid(), scene.model.shelf, cache.target(), i);
    state.x[t] = p.x;
    state.z[t] = p.z;
    state.yaw[t] = p.yaw;
    renderer.set_state(state);
    renderer.render(moved);
    bool same = true;
    for (size_t k = 0; k < moved.depth.size() && same; ++k)
      same = std::abs(moved.depth[k] - observed.depth[k]) <= options.depth_tolerance;
    ok[static_cast<size_t>(i)] = same;
  }
  return ok;
}

}  // namespace laxray
