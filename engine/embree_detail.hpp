#pragma once
// Embree plumbing shared by the renderer's translation units (renderer.cpp, shelf_hits.cpp):
// the process's device, the float mode, a tile's 16 primary rays and the shelf's cached hits.
// Internal to the engine: it includes Embree, so it is not installed (cmake/laxray_install.cmake).
#include <embree3/rtcore.h>
#include <emmintrin.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/base/shelf.hpp"

namespace laxray {

// one device per process, created on first use; errors arrive through the callback
inline void embree_error(void*, RTCError code, const char* str) {
  (void)code;
  (void)str;
}

inline RTCDevice embree_device() {
  static std::once_flag once;
  static RTCDevice device = nullptr;
  std::call_once(once, [] {
    // Embree's own build threads stay few so they do not fight OpenMP rollout threads
    device = rtcNewDevice("threads=1,set_affinity=0");
    if (!device) throw Error("Embree: cannot create a device");
    rtcSetDeviceErrorFunction(device, embree_error, nullptr);
  });
  return device;
}

// flush denormals on the calling thread, as Embree recommends for speed
inline void set_ftz_daz() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

// the separable parts of the ray directions (Renderer::ray_col_ / ray_row_, one plane per
// component c) and R[3c + 2], the part every pixel shares
struct RayTables {
  const double* col[3];  // col[c][u] = R[3c] (u + 0.5 - cx) / fx
  const double* row[3];  // row[c][v] = R[3c + 1] (v + 0.5 - cy) / fy
  double r2[3];          // R[3c + 2]
};

// a full tile: all 16 lanes in the image, traced
inline void full_tile_directions(RTCRay16& ray, int* valid, const RayTables& t, int u0, int v0) {
  const double* const* const col = t.col;
  const double* const* const row = t.row;
  const double* const r2 = t.r2;
  // two lanes per SSE2 double op; addpd / cvtpd2ps round exactly as addsd / cvtsd2ss
  float* const dir[3] = {ray.dir_x, ray.dir_y, ray.dir_z};
  for (int c = 0; c < 3; ++c) {
    const __m128d a01 = _mm_loadu_pd(col[c] + u0), a23 = _mm_loadu_pd(col[c] + u0 + 2);
    const __m128d z = _mm_set1_pd(r2[c]);
    for (int r = 0; r < 4; ++r) {
      const __m128d b = _mm_set1_pd(row[c][v0 + r]);
      const __m128 lo = _mm_cvtpd_ps(_mm_add_pd(_mm_add_pd(a01, b), z));
      const __m128 hi = _mm_cvtpd_ps(_mm_add_pd(_mm_add_pd(a23, b), z));
      _mm_store_ps(dir[c] + 4 * r, _mm_movelh_ps(lo, hi));
    }
  }
  for (int l = 0; l < 16; ++l) valid[l] = -1;
}

// an edge tile: lanes outside the image get a clamped (never traced) ray
inline void edge_tile_directions(RTCRay16& ray, int* valid, const RayTables& t, int u0, int v0,
                                 int W, int H) {
  const double* const* const col = t.col;
  const double* const* const row = t.row;
  const double* const r2 = t.r2;
  for (int l = 0; l < 16; ++l) {
    const int u = u0 + (l & 3), v = v0 + (l >> 2);
    valid[l] = (u < W && v < H) ? -1 : 0;
    const int uc = std::min(u, W - 1), vc = std::min(v, H - 1);
    ray.dir_x[l] = static_cast<float>(col[0][uc] + row[0][vc] + r2[0]);
    ray.dir_y[l] = static_cast<float>(col[1][uc] + row[1][vc] + r2[1]);
    ray.dir_z[l] = static_cast<float>(col[2][uc] + row[2][vc] + r2[2]);
  }
}

// a packet's directions (full or edge tile) for the tile at (u0, v0)
inline void tile_directions(RTCRay16& ray, int* valid, const RayTables& t, int u0, int v0, int W,
                            int H) {
  if (u0 + 4 <= W && v0 + 4 <= H)
    full_tile_directions(ray, valid, t, u0, v0);
  else
    edge_tile_directions(ray, valid, t, u0, v0, W, H);
}

// the rest of each ray (from the camera origin, unbounded) and no hit yet
inline void reset_packet(RTCRayHit16& rh, float ox, float oy, float oz) {
  for (int l = 0; l < 16; ++l) {
    rh.ray.org_x[l] = ox;
    rh.ray.org_y[l] = oy;
    rh.ray.org_z[l] = oz;
    rh.ray.tnear[l] = 0.0f;
    rh.ray.tfar[l] = INFINITY;
    rh.ray.mask[l] = 0xFFFFFFFF;
    rh.ray.time[l] = 0.0f;
    rh.ray.flags[l] = 0;
    rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
  }
}

// every pixel's shelf hit for one (shelf, camera): the shelf is static, so its hits are traced
// once, in a scene of its own, with render()'s packets. Tracing the objects from them gives a
// ray that meets no moved object bit for bit the same hit after any push; in one BVH shared with
// the objects, which of two shelf triangles meeting at an edge a ray reported, and so its
// depth's last bit, changed with the objects' layout (Renderer::render_regions relies on this)
struct ShelfHits {
  std::vector<float> t;   // (H x W) hit distance, INFINITY on a miss
  std::vector<float> ng;  // (H x W x 3) the hit triangle's geometric normal (shade)
};

// the shelf hits of (shelf, camera), traced on first use with render()'s packets (`rays` are the
// camera's ray tables) and kept in a small cache shared by all threads (shelf_hits.cpp)
std::shared_ptr<const ShelfHits> cached_shelf_hits(const Shelf& shelf, const Camera& camera,
                                                   const RayTables& rays,
                                                   const PinholeCamera& pinhole);

// a packet that starts at the shelf's hits: the objects' traversal is bounded by them (tfar)
// and a nearer object hit replaces them, as if the shelf had been traced first
inline void start_at_shelf(RTCRayHit16& rh, const ShelfHits& shelf, unsigned shelf_id,
                           const int* valid, int u0, int v0, int W) {
  for (int l = 0; l < 16; ++l) {
    if (!valid[l]) continue;
    const size_t p = static_cast<size_t>(v0 + (l >> 2)) * W + (u0 + (l & 3));
    const float t = shelf.t[p];
    if (!(t < INFINITY)) continue;
    rh.ray.tfar[l] = t;
    rh.hit.geomID[l] = shelf_id;
    rh.hit.Ng_x[l] = shelf.ng[3 * p];
    rh.hit.Ng_y[l] = shelf.ng[3 * p + 1];
    rh.hit.Ng_z[l] = shelf.ng[3 * p + 2];
  }
}

}  // namespace laxray
