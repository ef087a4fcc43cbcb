#pragma once
// The reference occupancy oracle: it reads the hidden scene, so it sits in privileged/ (used by
// tests, `laxray occupancy --reference` and the oracle benchmark), which no policy can link.
#include <cstdint>
#include <vector>

#include "laxray/engine/scene.hpp"
#include "laxray/perception/occupancy.hpp"

namespace laxray {

// Reference oracle, the paper's definition verbatim: for every grid pose, render the scene
// with the target moved there and compare the depth image with the observed one; consistent
// when every pixel agrees within the tolerance. Slow (one render per pose): a test oracle.
std::vector<uint8_t> reference_consistent_poses(const Scene& scene, const SilhouetteCache& cache,
                                                const OccupancyOptions& options = {});

}  // namespace laxray
