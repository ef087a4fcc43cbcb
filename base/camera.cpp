#include "laxray/base/camera.hpp"

#include <algorithm>
#include <cmath>

namespace laxray {

PinholeCamera::PinholeCamera(const Camera& camera)
    : intrinsics(camera), R(camera_rotation(camera)), origin(camera.position) {}

void PinholeCamera::to_camera(const double p[3], double out[3]) const {
  const double d[3] = {p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]};
  // R is orthogonal: camera = R^T (p - origin)
  out[0] = R[0] * d[0] + R[3] * d[1] + R[6] * d[2];
  out[1] = R[1] * d[0] + R[4] * d[1] + R[7] * d[2];
  out[2] = R[2] * d[0] + R[5] * d[1] + R[8] * d[2];
}

PixelRect prism_screen_rect(const PinholeCamera& cam, PolygonView fp, double height, double base) {
  const Camera& k = cam.intrinsics;
  const PixelRect whole{0, 0, k.width, k.height};
  double umin = kInf, umax = -kInf, vmin = kInf, vmax = -kInf;
  for (size_t i = 0; i < fp.n; ++i)
    for (double y : {base, base + height}) {
      const double p[3] = {fp.v[i].x, y, fp.v[i].z};
      double c[3];
      cam.to_camera(p, c);
      if (c[2] <= 1e-9) return whole;
      const double u = k.fx * c[0] / c[2] + k.cx, v = k.fy * c[1] / c[2] + k.cy;
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
  // pixel i's centre is at i + 0.5: it can be inside when umin - 0.5 <= i <= umax - 0.5
  PixelRect r;
  r.u0 = std::max(0, static_cast<int>(std::floor(umin - 0.5)));
  r.v0 = std::max(0, static_cast<int>(std::floor(vmin - 0.5)));
  r.u1 = std::min(k.width, static_cast<int>(std::ceil(umax - 0.5)) + 1);
  r.v1 = std::min(k.height, static_cast<int>(std::ceil(vmax - 0.5)) + 1);
  return r;
}

void render_prism_depth(const PinholeCamera& cam, const Prism& prism, const PixelRect& rect,
                        std::vector<float>& out) {
  const int w = std::max(0, rect.u1 - rect.u0), h = std::max(0, rect.v1 - rect.v0);
  out.assign(static_cast<size_t>(w) * h, 0.0f);
  const double o[3] = {cam.origin[0], cam.origin[1], cam.origin[2]};
  for (int v = rect.v0; v < rect.v1; ++v)
    for (int u = rect.u0; u < rect.u1; ++u) {
      double d[3];
      cam.ray_direction(u, v, d);
      const double t = ray_prism_entry(prism, o, d);
      if (t < kInf)
        out[static_cast<size_t>(v - rect.v0) * w + (u - rect.u0)] = static_cast<float>(t);
    }
}

}  // namespace laxray
