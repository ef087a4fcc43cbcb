#pragma once
// Pinhole projection and per-pixel rays of a Camera. Rays pass through pixel centres
// (u + 0.5, v + 0.5); a ray's direction has camera-frame z = 1, so the ray parameter of a hit
// is its depth (camera-frame z), the RGB-D convention.
#include <array>
#include <vector>

#include "laxray/base/geometry.hpp"
#include "laxray/base/shelf.hpp"

namespace laxray {

struct PinholeCamera {
  Camera intrinsics;
  std::array<double, 9> R;  // world-from-camera rotation, row-major
  std::array<double, 3> origin;

  explicit PinholeCamera(const Camera& camera);
  // world direction of the ray through pixel (u, v) (integer pixel, centre at +0.5)
  void ray_direction(double u, double v, double out[3]) const {
    const double a = (u + 0.5 - intrinsics.cx) / intrinsics.fx;
    const double b = (v + 0.5 - intrinsics.cy) / intrinsics.fy;
    out[0] = R[0] * a + R[1] * b + R[2];
    out[1] = R[3] * a + R[4] * b + R[5];
    out[2] = R[6] * a + R[7] * b + R[8];
  }
  // camera-frame coordinates of a world point
  void to_camera(const double p[3], double out[3]) const;
  // world point seen at pixel (u, v) (centre) with the given depth
  void back_project(double u, double v, double depth, double out[3]) const {
    double d[3];
    ray_direction(u, v, d);
    for (int k = 0; k < 3; ++k) out[k] = origin[k] + depth * d[k];
  }
  // pixel coordinates (continuous; pixel i spans [i, i + 1)) of a world point in front
  bool project(const double p[3], double& u, double& v) const {
    double c[3];
    to_camera(p, c);
    if (c[2] <= 1e-9) return false;
    u = intrinsics.fx * c[0] / c[2] + intrinsics.cx;
    v = intrinsics.fy * c[1] / c[2] + intrinsics.cy;
    return true;
  }
};

// Pixel rectangle [u0, u1) x [v0, v1), clipped to the image; empty when u0 >= u1 or v0 >= v1.
struct PixelRect {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  bool empty() const { return u0 >= u1 || v0 >= v1; }
};

// the smallest rectangle holding both (an empty one holds nothing)
inline PixelRect united(const PixelRect& a, const PixelRect& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return {a.u0 < b.u0 ? a.u0 : b.u0, a.v0 < b.v0 ? a.v0 : b.v0, a.u1 > b.u1 ? a.u1 : b.u1,
          a.v1 > b.v1 ? a.v1 : b.v1};
}

// the image rectangle that holds every pixel whose centre ray can hit a prism (world footprint
// extruded from `base` to base + `height`); the whole image when a vertex is at or behind the
// camera plane
PixelRect prism_screen_rect(const PinholeCamera& camera, PolygonView footprint_world, double height,
                            double base = 0.0);

// depth (camera z) of a prism rendered alone, per pixel of `rect`, 0 where the ray misses
// out: (rect height x rect width), row-major
void render_prism_depth(const PinholeCamera& camera, const Prism& prism, const PixelRect& rect,
                        std::vector<float>& out);

}  // namespace laxray
