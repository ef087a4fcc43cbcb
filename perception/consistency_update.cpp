#include "laxray/perception/consistency_update.hpp"

#include <algorithm>
#include <cstring>

#include "laxray/base/error.hpp"
#include "laxray/perception/consistency_detail.hpp"

namespace laxray {

ChangedPoses poses_meeting_change(const Observation& obs, const Observation& parent,
                                  const SilhouetteCache& cache, const PixelRect& changed) {
  const int W = obs.width();
  const PixelRect c{std::max(0, changed.u0), std::max(0, changed.v0), std::min(W, changed.u1),
                    std::min(obs.height(), changed.v1)};
  ChangedPoses out;
  if (c.empty()) return out;
  // which pixels of the rectangle really differ (a push leaves most of its bounding box as it
  // was), as a summed-area table: sat[(v + 1) * (cw + 1) + u + 1] = changed pixels in [0, v] x
  // [0, u] of the rectangle
  const int cw = c.u1 - c.u0, ch = c.v1 - c.v0;
  std::vector<int32_t> sat(static_cast<size_t>(cw + 1) * (ch + 1), 0);
  for (int v = 0; v < ch; ++v) {
    int32_t row = 0;
    for (int u = 0; u < cw; ++u) {
      const size_t p = static_cast<size_t>(v + c.v0) * W + (u + c.u0);
      const bool seen_differs = (obs.target_mask[p] != 0) != (parent.target_mask[p] != 0);
      out.target_changed |= seen_differs;
      row += seen_differs || obs.labels[p] != parent.labels[p] ||
             std::memcmp(&obs.depth[p], &parent.depth[p], sizeof(float)) != 0;
      sat[static_cast<size_t>(v + 1) * (cw + 1) + u + 1] =
          sat[static_cast<size_t>(v) * (cw + 1) + u + 1] + row;
    }
  }
  auto changed_in = [&](int u0, int v0, int u1, int v1) {  // rectangle coordinates
    const size_t s = static_cast<size_t>(cw + 1);
    return sat[v1 * s + u1] - sat[v0 * s + u1] - sat[v1 * s + u0] + sat[v0 * s + u0];
  };
  // the poses whose rectangle holds a changed pixel (no other pose's silhouette sees one)
  PixelRect band{W, obs.height(), 0, 0};
  for (int i = 0; i < cache.grid().size(); ++i) {
    const PixelRect& r = cache.pose(i).rect;
    const int u0 = std::max(r.u0, c.u0) - c.u0, u1 = std::min(r.u1, c.u1) - c.u0;
    const int v0 = std::max(r.v0, c.v0) - c.v0, v1 = std::min(r.v1, c.v1) - c.v0;
    if (r.empty() || u0 >= u1 || v0 >= v1 || changed_in(u0, v0, u1, v1) == 0) continue;
    out.poses.push_back(i);
    band = {std::min(band.u0, r.u0), std::min(band.v0, r.v0), std::max(band.u1, r.u1),
            std::max(band.v1, r.v1)};
  }
  if (!out.poses.empty()) out.band = band;
  return out;
}

std::vector<uint8_t> consistent_poses_update(const Observation& obs, const SilhouetteCache& cache,
                                             const OccupancyOptions& options,
                                             const Observation& parent,
                                             const std::vector<uint8_t>& parent_flags,
                                             const PixelRect& changed) {
  check_occupancy_sizes(obs, cache);
  check_occupancy_sizes(parent, cache);
  if (parent_flags.size() != static_cast<size_t>(cache.grid().size()))
    throw Error("occupancy: the parent's pose flags do not match the grid");
  const ChangedPoses affected = poses_meeting_change(obs, parent, cache, changed);
  if (affected.target_changed) return consistent_poses(obs, cache, options);
  // only the poses whose rectangle meets the change can decide differently
  std::vector<uint8_t> ok = parent_flags;
  if (!affected.poses.empty()) test_poses(obs, cache, options, affected.band, &affected.poses, ok);
  return ok;
}

}  // namespace laxray
