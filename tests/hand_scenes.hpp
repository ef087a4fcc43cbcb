#pragma once
// Hand-built scenes for the policy and rollout tests, on the default shelf (x in [-0.25, 0.25],
// z in [0, 0.56]) and camera, one silhouette cache shared by all of them, and the observation
// a scene's render gives.
#include <memory>
#include <string>
#include <vector>

#include "laxray/bench/rollout.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/engine/scene.hpp"
#include "laxray/perception/occupancy.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/policies/policy.hpp"

namespace laxray::test {

struct Builder {
  Scene scene;
  int add(ObjectKind kind, const std::vector<Vec2>& fp, double x, double z, double height) {
    const int i = static_cast<int>(scene.model.add_object(kind, fp, height, {100, 100, 100}));
    scene.state.x.push_back(x);
    scene.state.z.push_back(z);
    scene.state.yaw.push_back(0);
    if (!scene.state.support.empty()) scene.state.support.push_back(-1);
    return i;
  }
  // a 0.10 m tall box spanning x in [x0, x1], centred at depth z, sz deep
  int box(double x0, double x1, double z, double sz = 0.06) {
    return add(ObjectKind::kCuboid, box_footprint(x1 - x0, sz), 0.5 * (x0 + x1), z, 0.10);
  }
  // an object resting on object `support` (the scene becomes stacked)
  int on(int support, ObjectKind kind, const std::vector<Vec2>& fp, double x, double z,
         double height) {
    const int i = add(kind, fp, x, z, height);
    scene.state.support.resize(scene.state.x.size(), -1);
    scene.state.support[static_cast<size_t>(i)] = support;
    return i;
  }
  // the default 0.07 m cube target
  int target(double x, double z) {
    return add(ObjectKind::kTarget, box_footprint(0.07, 0.07), x, z, 0.07);
  }
};

// default camera, shelf and target
inline std::shared_ptr<const SilhouetteCache> shared_cache() {
  static const auto cache =
      std::make_shared<const SilhouetteCache>(Camera{}, Shelf{}, TargetShape{}, PoseGrid{});
  return cache;
}

// what the camera sees of a scene in its current state
inline Observation observe(const Scene& scene) {
  Renderer r(scene.model);
  r.set_state(scene.state);
  Frame f;
  r.render(f);
  return make_observation(scene.model, f);
}

// a whole rollout of `policy` with the exact oracle (shared cache), optionally with sensor noise
// keyed by `noise_key`
inline RolloutResult oracle_rollout(const Scene& scene, const std::string& policy,
                                    const NoiseModel* noise = nullptr, uint64_t noise_key = 0) {
  OraclePerception perception(PoseGrid{}, OccupancyOptions{}, shared_cache());
  const std::unique_ptr<Policy> p = make_policy(policy, perception);
  RolloutConfig c;
  c.noise = noise;
  c.noise_key = noise_key;
  return run_rollout(scene, *p, c);
}

}  // namespace laxray::test
