#pragma once
// The oracle's incremental update: the consistent poses of an observation that differs from
// its parent only inside a pixel rectangle (DER-n's predicted observations), re-testing only
// the poses the change can affect.
#include <cstdint>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/observation.hpp"
#include "laxray/perception/consistency.hpp"
#include "laxray/perception/pose_grid.hpp"

namespace laxray {

// What a change confined to the pixel rectangle `changed` can affect, between `obs` and
// `parent` (equal outside it): the poses whose screen rectangle holds a pixel that differs (no
// other pose's silhouette sees one), the union of their rectangles, and whether the seen target
// differs (then every pose's coverage rule changes).
struct ChangedPoses {
  std::vector<int> poses;
  PixelRect band{0, 0, 0, 0};
  bool target_changed = false;
};
ChangedPoses poses_meeting_change(const Observation& obs, const Observation& parent,
                                  const SilhouetteCache& cache, const PixelRect& changed);

// The same flags for `obs`, an observation that equals `parent` outside the pixel rectangle
// `changed` (DER-n's predicted observations: a push changes a few columns), given the parent's
// flags: only the poses whose rectangle meets `changed` are tested again; every pose when the
// seen target differs inside it. Equal to consistent_poses(obs, ...) pose for pose (tested).
std::vector<uint8_t> consistent_poses_update(const Observation& obs, const SilhouetteCache& cache,
                                             const OccupancyOptions& options,
                                             const Observation& parent,
                                             const std::vector<uint8_t>& parent_flags,
                                             const PixelRect& changed);

}  // namespace laxray
