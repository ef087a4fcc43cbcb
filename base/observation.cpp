#include "laxray/base/observation.hpp"

#include <cmath>
#include <sstream>
#include <string>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"

namespace laxray {

void validate_observation(const Observation& obs) {
  if (obs.camera.width < 1 || obs.camera.height < 1 || obs.camera.width > 8192 ||
      obs.camera.height > 8192)
    throw Error("observation: camera image size must be in [1, 8192] pixels");
  const size_t n = obs.pixels();
  if (obs.depth.size() != n || obs.labels.size() != n || obs.target_mask.size() != n)
    throw Error("observation: depth, labels and target mask must all be " +
                std::to_string(obs.camera.width) + "x" + std::to_string(obs.camera.height) +
                " (the camera's image size)");
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(obs.depth[i]) || obs.depth[i] < 0)
      throw Error("observation: depth at pixel (" + std::to_string(i % obs.camera.width) + ", " +
                  std::to_string(i / obs.camera.width) + ") is NaN, infinite or negative");
  const TargetShape& t = obs.target;
  if (!(t.width > 0) || !(t.depth > 0) || !(t.height > 0) || !std::isfinite(t.width) ||
      !std::isfinite(t.depth) || !std::isfinite(t.height))
    throw Error("observation: the target shape must have positive finite width, depth, height");
  if (!(obs.reveal > 0 && obs.reveal <= 1)) {
    std::ostringstream got;
    got << obs.reveal;
    throw Error("observation: reveal must be in (0, 1] (got " + got.str() + ")");
  }
}

std::vector<float> empty_shelf_depth(const Camera& camera, const Shelf& s) {
  // the same five boards as the renderer
  const double W = s.width / 2, D = s.depth, H = s.height, T = s.wall_thickness;
  const double boards[5][6] = {{-W - T, -T, 0, -W, H + T, D + T},
                               {W, -T, 0, W + T, H + T, D + T},
                               {-W - T, -T, D, W + T, H + T, D + T},
                               {-W - T, -T, 0, W + T, 0, D + T},
                               {-W - T, H, 0, W + T, H + T, D + T}};
  const PinholeCamera cam(camera);
  std::vector<float> depth(static_cast<size_t>(camera.width) * camera.height, 0.0f);
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u) {
      double d[3];
      cam.ray_direction(u, v, d);
      double t = kInf;
      for (const auto& b : boards) t = std::min(t, ray_box_entry(b, b + 3, o, d));
      if (t < kInf) depth[static_cast<size_t>(v) * camera.width + u] = static_cast<float>(t);
    }
  return depth;
}

}  // namespace laxray
