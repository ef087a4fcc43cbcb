#pragma once
// The simulator's side of the observation boundary: turn a rendered frame into what a robot
// sees (policies/observation.hpp), and the reference occupancy oracle that uses hidden state.
#include "engine/renderer.hpp"
#include "engine/scene.hpp"
#include "policies/observation.hpp"
#include "policies/occupancy.hpp"

namespace laxray {

// the target's shape as the robot knows it (the scene's target must be a centred cuboid)
TargetShape scene_target_shape(const SceneModel& model);

// labels = segmentation ids of the occluders (2 + object index), target pixels moved to the
// target mask; shelf and background become kNoObject
Observation make_observation(const SceneModel& model, const Frame& frame);

// object index behind an observation label (the simulator's side of the mapping), -1 if none
inline int object_of_label(uint8_t label) {
  return label >= kSegObjectBase ? static_cast<int>(label) - kSegObjectBase : -1;
}

// Reference oracle, the paper's definition verbatim: for every grid pose, render the scene
// with the target moved there and compare the depth image with the observed one; consistent
// when every pixel agrees within the tolerance. Slow (one render per pose): a test oracle.
std::vector<uint8_t> reference_consistent_poses(const Scene& scene, const SilhouetteCache& cache,
                                                const OccupancyOptions& options = {});

}  // namespace laxray
