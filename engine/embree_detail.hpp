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
#include <cstdlib>
#include <memory>
#include <mutex>
#include <string>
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
    std::string config = "threads=1,set_affinity=0";
    // LAXRAY_EMBREE_ISA picks the kernels Embree dispatches to (sse2 ... avx512): the
    // determinism test runs the same rollouts on each, standing in for other machines
    if (const char* isa = std::getenv("LAXRAY_EMBREE_ISA"); isa && *isa) {
      const std::string v = isa;
      if (v != "sse2" && v != "sse4.2" && v != "avx" && v != "avx2" && v != "avx512")
        throw Error("LAXRAY_EMBREE_ISA: '" + v + "' is none of sse2, sse4.2, avx, avx2, avx512");
      config += ",isa=" + v;
    }
    device = rtcNewDevice(config.c_str());
    if (!device) throw Error("Embree: cannot create a device");
    rtcSetDeviceErrorFunction(device, embree_error, nullptr);
  });
  return device;
}

// denormals flushed on the calling thread for the scope's lifetime, as Embree recommends for
// speed; the caller's floating-point mode (MXCSR) is restored on every exit, exceptions included,
// so no code outside the renderer ever runs under it
class FtzDazScope {
 public:
  FtzDazScope() : csr_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
  ~FtzDazScope() { _mm_setcsr(csr_); }
  FtzDazScope(const FtzDazScope&) = delete;
  FtzDazScope& operator=(const FtzDazScope&) = delete;

 private:
  unsigned csr_;
};

// Exact hits. Embree reports which triangle a ray meets first, and its own t and Ng; but its
// t comes from the kernels it dispatches to at run time (SSE 4-wide or AVX2 8-wide packets,
// with or without FMA, and the rcpps reciprocal, whose bits differ between CPU vendors), so the
// same build gave other depths' last bits, and other decisions, on other machines. The depth
// and normal are recomputed here from the reported triangle alone, in double with plain IEEE
// operations (no contraction: -ffp-contract=off), the same on every machine; only which
// triangle a ray meets is Embree's (it differs between kernels only for rays that graze an
// edge). docs/determinism.md
struct TriangleMesh {
  const float* vertices;    // (n_vertices x 3)
  const unsigned* indices;  // (n_triangles x 3)
};

// lane l's hit on its triangle `prim` of `mesh`: the ray parameter t along the packet's (float)
// direction from its (float) origin, rounded once to float, and the triangle's normal
// cross(b - a, c - a) (unnormalised, as Embree's Ng); false (t and ng untouched) for a ray in
// the triangle's plane, which meets it only edge-on
inline bool exact_hit(const TriangleMesh& mesh, unsigned prim, const RTCRay16& ray, int l, float& t,
                      float ng[3]) {
  const unsigned* tri = mesh.indices + 3 * static_cast<size_t>(prim);
  const float* a = mesh.vertices + 3 * static_cast<size_t>(tri[0]);
  const float* b = mesh.vertices + 3 * static_cast<size_t>(tri[1]);
  const float* c = mesh.vertices + 3 * static_cast<size_t>(tri[2]);
  const double e1[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
  const double e2[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
  const double n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                       e1[0] * e2[1] - e1[1] * e2[0]};
  const double ao[3] = {double(a[0]) - ray.org_x[l], double(a[1]) - ray.org_y[l],
                        double(a[2]) - ray.org_z[l]};
  const double num = n[0] * ao[0] + n[1] * ao[1] + n[2] * ao[2];
  const double den = n[0] * ray.dir_x[l] + n[1] * ray.dir_y[l] + n[2] * ray.dir_z[l];
  const double exact = num / den;
  if (!(exact >= 0.0) || !std::isfinite(exact)) return false;
  t = static_cast<float>(exact);
  for (int k = 0; k < 3; ++k) ng[k] = static_cast<float>(n[k]);
  return true;
}

// the packet's hits on `mesh` (geometry `geom_id`) made exact (exact_hit), lane by lane
inline void exact_hits(RTCRayHit16& rh, const int* valid, const TriangleMesh& mesh,
                       unsigned geom_id) {
  for (int l = 0; l < 16; ++l) {
    if (!valid[l] || rh.hit.geomID[l] != geom_id) continue;
    float ng[3];
    if (!exact_hit(mesh, rh.hit.primID[l], rh.ray, l, rh.ray.tfar[l], ng)) continue;
    rh.hit.Ng_x[l] = ng[0];
    rh.hit.Ng_y[l] = ng[1];
    rh.hit.Ng_z[l] = ng[2];
  }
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
