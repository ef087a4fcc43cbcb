#include "laxray/privileged/reference_oracle.hpp"

#include <cmath>

#include "laxray/engine/renderer.hpp"

namespace laxray {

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
