#include "laxray/engine/observe.hpp"

#include <cmath>

#include "laxray/base/error.hpp"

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
  const size_t n = f.seg.size();
  obs.labels.resize(n);
  obs.target_mask.resize(n);
  const uint8_t target = seg_id_of_object(m.target);
  const uint8_t* seg = f.seg.data();
  uint8_t* labels = obs.labels.data();
  uint8_t* mask = obs.target_mask.data();
  // branch-free, so the compiler vectorises it: this runs on every observation of every rollout
  for (size_t p = 0; p < n; ++p) {
    const uint8_t s = seg[p];
    const bool is_target = s == target;
    mask[p] = is_target;
    labels[p] = (s >= kSegObjectBase && !is_target) ? s : kNoObject;
  }
  return obs;
}

}  // namespace laxray
