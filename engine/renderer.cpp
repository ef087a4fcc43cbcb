#include "laxray/engine/renderer.hpp"

#include <embree3/rtcore.h>
#include <emmintrin.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>

#include "laxray/base/error.hpp"

namespace laxray {

namespace {

// one device per process, created on first use; errors arrive through the callback
void embree_error(void*, RTCError code, const char* str) {
  (void)code;
  (void)str;
}

RTCDevice embree_device() {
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
void set_ftz_daz() {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

// append an axis-aligned box as 12 triangles
void add_box(std::vector<float>& v, std::vector<unsigned>& t, const float lo[3],
             const float hi[3]) {
  const unsigned base = static_cast<unsigned>(v.size() / 3);
  for (int k = 0; k < 8; ++k) {
    v.push_back(k & 1 ? hi[0] : lo[0]);
    v.push_back(k & 2 ? hi[1] : lo[1]);
    v.push_back(k & 4 ? hi[2] : lo[2]);
  }
  const unsigned quads[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                                {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  for (const auto& q : quads) {
    t.insert(t.end(), {base + q[0], base + q[1], base + q[2]});
    t.insert(t.end(), {base + q[0], base + q[2], base + q[3]});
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

// the packet's outputs, lane order (quad r = tile row r)
struct PacketOutputs {
  alignas(64) float d16[16];     // depth, 0 on a miss
  alignas(64) uint32_t i16[16];  // seg_lut_ index per lane
  alignas(64) float c16[16];     // shade, filled only when shading
};

// depth and seg_lut_ index ([0] background, [1] shelf, [2 + t] object mesh triangle t) per
// lane; misses are depth 0, background
inline void packet_depth_and_lut_index(const RTCRayHit16& rh, unsigned objects_id,
                                       unsigned shelf_id, PacketOutputs& o) {
  float* const d16 = o.d16;
  uint32_t* const i16 = o.i16;
  const __m128i miss = _mm_set1_epi32(-1), obj = _mm_set1_epi32(static_cast<int>(objects_id)),
                shelf = _mm_set1_epi32(static_cast<int>(shelf_id)), two = _mm_set1_epi32(2),
                one = _mm_set1_epi32(1);
  for (int q = 0; q < 4; ++q) {
    const __m128i g = _mm_load_si128(reinterpret_cast<const __m128i*>(rh.hit.geomID + 4 * q));
    const __m128i prim = _mm_load_si128(reinterpret_cast<const __m128i*>(rh.hit.primID + 4 * q));
    const __m128 hit = _mm_castsi128_ps(_mm_andnot_si128(_mm_cmpeq_epi32(g, miss), miss));
    // +0.0f (all bits clear) on a miss, tfar on a hit
    _mm_store_ps(d16 + 4 * q, _mm_and_ps(_mm_load_ps(rh.ray.tfar + 4 * q), hit));
    const __m128i idx =
        _mm_or_si128(_mm_and_si128(_mm_cmpeq_epi32(g, obj), _mm_add_epi32(prim, two)),
                     _mm_and_si128(_mm_cmpeq_epi32(g, shelf), one));
    _mm_store_si128(reinterpret_cast<__m128i*>(i16 + 4 * q), idx);
  }
}

// the Lambert factor per lane (0 on a miss)
inline void packet_shade(const RTCRayHit16& rh, PacketOutputs& o) {
  float* const c16 = o.c16;
  for (int l = 0; l < 16; ++l) {
    // |cos| between the ray and the geometric normal, with some ambient light
    const float nx = rh.hit.Ng_x[l], ny = rh.hit.Ng_y[l], nz = rh.hit.Ng_z[l];
    const float dx = rh.ray.dir_x[l], dy = rh.ray.dir_y[l], dz = rh.ray.dir_z[l];
    const float c = std::abs(nx * dx + ny * dy + nz * dz) /
                    std::sqrt((nx * nx + ny * ny + nz * nz) * (dx * dx + dy * dy + dz * dz));
    c16[l] = rh.hit.geomID[l] != RTC_INVALID_GEOMETRY_ID ? 0.35f + 0.65f * c : 0.0f;
  }
}

// where trace_tiles writes a packet's pixels: the frame's images (shade null without shading),
// its width and the segmentation-id lookup
struct TileSink {
  float* depth;
  uint8_t* seg;
  float* shade;
  const uint8_t* seg_lut;
  int W;
  bool with_shade;
};

// a full tile: one 4-pixel row copy per tile row
inline void write_full_tile(const TileSink& sink, int u0, int v0, const PacketOutputs& o) {
  const float *const d16 = o.d16, *const c16 = o.c16;
  const uint32_t* const i16 = o.i16;
  float* const depth = sink.depth;
  uint8_t* const seg = sink.seg;
  float* const shade = sink.shade;
  const uint8_t* const seg_lut = sink.seg_lut;
  const int W = sink.W;
  const bool with_shade = sink.with_shade;
  for (int r = 0; r < 4; ++r) {
    const size_t p = static_cast<size_t>(v0 + r) * W + u0;
    std::memcpy(depth + p, d16 + 4 * r, 4 * sizeof(float));
    const uint8_t s4[4] = {seg_lut[i16[4 * r]], seg_lut[i16[4 * r + 1]], seg_lut[i16[4 * r + 2]],
                           seg_lut[i16[4 * r + 3]]};
    std::memcpy(seg + p, s4, 4);
    if (with_shade) std::memcpy(shade + p, c16 + 4 * r, 4 * sizeof(float));
  }
}

// an edge tile: only the lanes inside the image
inline void write_edge_tile(const TileSink& sink, int u0, int v0, const int* valid,
                            const PacketOutputs& o) {
  const float *const d16 = o.d16, *const c16 = o.c16;
  const uint32_t* const i16 = o.i16;
  float* const depth = sink.depth;
  uint8_t* const seg = sink.seg;
  float* const shade = sink.shade;
  const uint8_t* const seg_lut = sink.seg_lut;
  const int W = sink.W;
  const bool with_shade = sink.with_shade;
  for (int l = 0; l < 16; ++l) {
    if (!valid[l]) continue;
    const size_t p = static_cast<size_t>(v0 + (l >> 2)) * W + (u0 + (l & 3));
    depth[p] = d16[l];
    seg[p] = seg_lut[i16[l]];
    if (with_shade) shade[p] = c16[l];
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

// the shelf boards: two sides, back, floor, top (they overlap at the edges, which is harmless),
// as one triangle geometry
RTCGeometry shelf_geometry(RTCDevice device, const Shelf& s) {
  const float W = static_cast<float>(s.width / 2), D = static_cast<float>(s.depth),
              H = static_cast<float>(s.height), T = static_cast<float>(s.wall_thickness);
  std::vector<float> v;
  std::vector<unsigned> t;
  const float boards[5][6] = {{-W - T, -T, 0, -W, H + T, D + T},
                              {W, -T, 0, W + T, H + T, D + T},
                              {-W - T, -T, D, W + T, H + T, D + T},
                              {-W - T, -T, 0, W + T, 0, D + T},
                              {-W - T, H, 0, W + T, H + T, D + T}};
  for (const auto& b : boards) add_box(v, t, b, b + 3);
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  std::memcpy(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                      3 * sizeof(float), v.size() / 3),
              v.data(), v.size() * sizeof(float));
  std::memcpy(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                      3 * sizeof(unsigned), t.size() / 3),
              t.data(), t.size() * sizeof(unsigned));
  rtcCommitGeometry(g);
  return g;
}

}  // namespace

// every pixel's shelf hit for one (shelf, camera): the shelf is static, so its hits are traced
// once, in a scene of its own, with render()'s packets. Tracing the objects from them gives a
// ray that meets no moved object bit for bit the same hit after any push; in one BVH shared with
// the objects, which of two shelf triangles meeting at an edge a ray reported, and so its
// depth's last bit, changed with the objects' layout (Renderer::render_regions relies on this)
struct ShelfHits {
  std::vector<float> t;   // (H x W) hit distance, INFINITY on a miss
  std::vector<float> ng;  // (H x W x 3) the hit triangle's geometric normal (shade)
};

void* new_embree_shelf_scene(const Shelf& shelf) {
  RTCDevice device = embree_device();
  RTCScene scene = rtcNewScene(device);
  RTCGeometry g = shelf_geometry(device, shelf);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(scene);
  return scene;
}

namespace {

std::shared_ptr<const ShelfHits> trace_shelf_hits(const Shelf& shelf, const RayTables& rays,
                                                  const PinholeCamera& camera) {
  const unsigned csr = _mm_getcsr();
  set_ftz_daz();
  RTCScene scene = static_cast<RTCScene>(new_embree_shelf_scene(shelf));
  const int W = camera.intrinsics.width, H = camera.intrinsics.height;
  auto hits = std::make_shared<ShelfHits>();
  hits->t.assign(static_cast<size_t>(W) * H, INFINITY);
  hits->ng.assign(3 * static_cast<size_t>(W) * H, 0.0f);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  std::memset(&rh, 0, sizeof rh);
  for (int v0 = 0; v0 < H; v0 += 4)
    for (int u0 = 0; u0 < W; u0 += 4) {
      tile_directions(rh.ray, valid, rays, u0, v0, W, H);
      reset_packet(rh, static_cast<float>(camera.origin[0]), static_cast<float>(camera.origin[1]),
                   static_cast<float>(camera.origin[2]));
      rtcIntersect16(valid, scene, &context, &rh);
      for (int l = 0; l < 16; ++l) {
        if (!valid[l] || rh.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID) continue;
        const size_t p = static_cast<size_t>(v0 + (l >> 2)) * W + (u0 + (l & 3));
        hits->t[p] = rh.ray.tfar[l];
        hits->ng[3 * p] = rh.hit.Ng_x[l];
        hits->ng[3 * p + 1] = rh.hit.Ng_y[l];
        hits->ng[3 * p + 2] = rh.hit.Ng_z[l];
      }
    }
  rtcReleaseScene(scene);
  _mm_setcsr(csr);
  return hits;
}

// the shelf hits of recent (shelf, camera) pairs, shared by the Renderers of all threads; a few
// entries, since a jittered camera (sensor noise) is new on every reset. The hits are a pure
// function of the key, so sharing never changes a pixel.
std::shared_ptr<const ShelfHits> cached_shelf_hits(const Shelf& shelf, const Camera& camera,
                                                   const RayTables& rays,
                                                   const PinholeCamera& pinhole) {
  struct Entry {
    Shelf shelf;
    Camera camera;
    std::shared_ptr<const ShelfHits> hits;
  };
  static std::mutex mutex;
  static std::vector<Entry> recent;  // most recently used last
  constexpr size_t kEntries = 8;
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (size_t i = 0; i < recent.size(); ++i)
      if (recent[i].shelf == shelf && recent[i].camera == camera) {
        std::rotate(recent.begin() + static_cast<long>(i),
                    recent.begin() + static_cast<long>(i) + 1, recent.end());
        return recent.back().hits;
      }
  }
  std::shared_ptr<const ShelfHits> hits = trace_shelf_hits(shelf, rays, pinhole);
  std::lock_guard<std::mutex> lock(mutex);
  if (recent.size() == kEntries) recent.erase(recent.begin());
  recent.push_back({shelf, camera, hits});
  return hits;
}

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

}  // namespace

Renderer::Renderer(const SceneModel& model) : model_(model), camera_(model.camera) {
  RTCDevice device = embree_device();
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_LOW);
  scene_ = scene;

  // object prisms: 2n vertices (bottom ring, top ring), n-2 triangles per cap, 2n per side
  std::vector<unsigned> tris;
  unsigned vertices = 0;
  seg_lut_ = {kSegBackground, kSegShelf};
  for (size_t i = 0; i < model.object_count(); ++i) {
    const unsigned n = model.footprint_count[i], b = vertices;
    vertex_offset_.push_back(b);
    for (unsigned k = 1; k + 1 < n; ++k) {
      tris.insert(tris.end(), {b, b + k + 1, b + k});              // bottom
      tris.insert(tris.end(), {b + n, b + n + k, b + n + k + 1});  // top
    }
    for (unsigned k = 0; k < n; ++k) {
      const unsigned k1 = (k + 1) % n;
      tris.insert(tris.end(), {b + k, b + k1, b + n + k1});
      tris.insert(tris.end(), {b + k, b + n + k1, b + n + k});
    }
    seg_lut_.resize(2 + tris.size() / 3, seg_id_of_object(static_cast<int>(i)));
    vertices += 2 * n;
  }
  hidden_.assign(model.object_count(), 0);
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_LOW);
  rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                          std::max(1u, vertices));
  std::memcpy(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                      3 * sizeof(unsigned), tris.size() / 3),
              tris.data(), tris.size() * sizeof(unsigned));
  objects_ = g;
  rtcAttachGeometryByID(scene, g, objects_id_);

  // the per-column and per-row products of ray_direction (same operations, same rounding,
  // under the FTZ/DAZ mode that render() uses; the caller's mode is restored)
  const unsigned csr = _mm_getcsr();
  set_ftz_daz();
  const Camera& k = camera_.intrinsics;
  const std::array<double, 9>& R = camera_.R;
  ray_col_.resize(3 * static_cast<size_t>(std::max(0, k.width)));
  ray_row_.resize(3 * static_cast<size_t>(std::max(0, k.height)));
  for (int u = 0; u < k.width; ++u) {
    const double a = (static_cast<double>(u) + 0.5 - k.cx) / k.fx;
    for (int c = 0; c < 3; ++c) ray_col_[static_cast<size_t>(c) * k.width + u] = R[3 * c] * a;
  }
  for (int v = 0; v < k.height; ++v) {
    const double b = (static_cast<double>(v) + 0.5 - k.cy) / k.fy;
    for (int c = 0; c < 3; ++c) ray_row_[static_cast<size_t>(c) * k.height + v] = R[3 * c + 1] * b;
  }
  _mm_setcsr(csr);
  const int W = k.width, H = k.height;
  const RayTables rays{{ray_col_.data(), ray_col_.data() + W, ray_col_.data() + 2 * W},
                       {ray_row_.data(), ray_row_.data() + H, ray_row_.data() + 2 * H},
                       {R[2], R[5], R[8]}};
  shelf_hits_ = cached_shelf_hits(model.shelf, model.camera, rays, camera_);
  // before the first set_state every tile is traced
  object_tiles_.assign(static_cast<size_t>((W + 3) / 4) * ((H + 3) / 4), 1);
}

Renderer::~Renderer() {
  rtcReleaseGeometry(static_cast<RTCGeometry>(objects_));
  rtcReleaseScene(static_cast<RTCScene>(scene_));
}

void Renderer::set_hidden(int object, bool hidden) {
  hidden_.at(static_cast<size_t>(object)) = hidden;
}

void Renderer::set_state(const SceneState& state) {
  RTCGeometry g = static_cast<RTCGeometry>(objects_);
  float* v = static_cast<float*>(rtcGetGeometryBufferData(g, RTC_BUFFER_TYPE_VERTEX, 0));
  for (size_t i = 0; i < model_.object_count(); ++i) {
    const double c = std::cos(state.yaw[i]), s = std::sin(state.yaw[i]);
    const PolygonView fp = model_.local_footprint(i);
    // a hidden object collapses to a degenerate prism far below the floor (never hit)
    const double h = hidden_[i] ? 0.0 : model_.height[i];
    const double drop = hidden_[i] ? -1e3 : 0.0;
    float* out = v + 3 * vertex_offset_[i];
    for (size_t k = 0; k < fp.n; ++k) {
      const double x = state.x[i] + c * fp.v[k].x - s * fp.v[k].z;
      const double z = state.z[i] + s * fp.v[k].x + c * fp.v[k].z;
      float* lo = out + 3 * k;
      float* hi = out + 3 * (k + fp.n);
      lo[0] = hi[0] = static_cast<float>(x);
      lo[2] = hi[2] = static_cast<float>(z);
      lo[1] = static_cast<float>(drop);
      hi[1] = static_cast<float>(drop + h);
    }
  }
  rtcUpdateGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(g);
  rtcCommitScene(static_cast<RTCScene>(scene_));
  mark_object_tiles(state);
}

void Renderer::mark_object_tiles(const SceneState& state) {
  // a ray outside every object's rectangle meets no object: its tile keeps the shelf's hits
  // (exactly what tracing it would give), so only the marked tiles are traced
  const Camera& k = camera_.intrinsics;
  const int tiles_u = (k.width + 3) / 4, tiles_v = (k.height + 3) / 4;
  object_tiles_.assign(static_cast<size_t>(tiles_u) * tiles_v, skip_object_free_tiles_ ? 0 : 1);
  for (size_t i = 0; i < model_.object_count() && skip_object_free_tiles_; ++i) {
    if (hidden_[i]) continue;
    const PixelRect r = object_pixel_rect(model_, state, i);
    if (r.empty()) continue;
    for (int tv = r.v0 / 4; tv <= (r.v1 - 1) / 4; ++tv)
      std::memset(&object_tiles_[static_cast<size_t>(tv) * tiles_u + r.u0 / 4], 1,
                  static_cast<size_t>((r.u1 - 1) / 4 - r.u0 / 4 + 1));
  }
}

void Renderer::render(Frame& out, bool with_shade) const {
  const Camera& k = camera_.intrinsics;
  const int W = k.width, H = k.height;
  out.width = W;
  out.height = H;
  const size_t pixels = static_cast<size_t>(W) * H;
  // every pixel is written below (0 / background where nothing is hit): no clearing pass
  out.depth.resize(pixels);
  out.seg.resize(pixels);
  if (with_shade) out.shade.resize(pixels);
  trace_tiles(out, with_shade, 0, 0, W, H);
}

void Renderer::render_region(Frame& out, const PixelRect& rect) const {
  const Camera& k = camera_.intrinsics;
  const int W = k.width, H = k.height;
  const size_t pixels = static_cast<size_t>(W) * H;
  if (out.width != W || out.height != H || out.depth.size() != pixels || out.seg.size() != pixels)
    throw Error("render_region: the frame must be a full render of this camera's size");
  // the 4x4 tiles that meet the rectangle, on render()'s tile grid
  const int u0 = std::max(0, rect.u0) / 4 * 4, v0 = std::max(0, rect.v0) / 4 * 4;
  const int u1 = std::min(W, rect.u1), v1 = std::min(H, rect.v1);
  if (u0 < u1 && v0 < v1) trace_tiles(out, false, u0, v0, u1, v1);
}

int Renderer::render_regions(Frame& out, const std::vector<PixelRect>& rects,
                             bool with_shade) const {
  const Camera& k = camera_.intrinsics;
  const int W = k.width, H = k.height;
  const size_t pixels = static_cast<size_t>(W) * H;
  if (out.width != W || out.height != H || out.depth.size() != pixels || out.seg.size() != pixels ||
      (with_shade && out.shade.size() != pixels))
    throw Error("render_regions: the frame must be a full render of this camera's size");
  // (tile rows x tile columns) the tiles that meet a rectangle, on render()'s tile grid
  const int tiles_u = (W + 3) / 4, tiles_v = (H + 3) / 4;
  std::vector<uint8_t> marked(static_cast<size_t>(tiles_u) * tiles_v, 0);
  for (const PixelRect& r : rects) {
    const int u0 = std::max(0, r.u0), v0 = std::max(0, r.v0);
    const int u1 = std::min(W, r.u1), v1 = std::min(H, r.v1);
    if (u0 >= u1 || v0 >= v1) continue;
    for (int tv = v0 / 4; tv <= (v1 - 1) / 4; ++tv)
      std::memset(&marked[static_cast<size_t>(tv) * tiles_u + u0 / 4], 1,
                  static_cast<size_t>((u1 - 1) / 4 - u0 / 4 + 1));
  }
  // each run of marked tiles in a tile row is one trace_tiles call
  int traced = 0;
  for (int tv = 0; tv < tiles_v; ++tv) {
    const uint8_t* row = &marked[static_cast<size_t>(tv) * tiles_u];
    for (int tu = 0; tu < tiles_u;) {
      if (!row[tu]) {
        ++tu;
        continue;
      }
      int end = tu;
      while (end < tiles_u && row[end]) ++end;
      trace_tiles(out, with_shade, 4 * tu, 4 * tv, std::min(W, 4 * end), std::min(H, 4 * tv + 4));
      traced += end - tu;
      tu = end;
    }
  }
  return traced;
}

void Renderer::trace_tiles(Frame& out, bool with_shade, int tile_u0, int tile_v0, int u_end,
                           int v_end) const {
  set_ftz_daz();
  const Camera& k = camera_.intrinsics;
  const int W = k.width, H = k.height;
  // where the packets' pixels go (no shade image without shading)
  float* const shade = with_shade ? out.shade.data() : nullptr;
  const TileSink sink{out.depth.data(), out.seg.data(), shade, seg_lut_.data(), W, with_shade};
  const unsigned shelf_id = shelf_id_, objects_id = objects_id_;

  RTCScene scene = static_cast<RTCScene>(scene_);
  const ShelfHits& shelf = *shelf_hits_;
  const int tiles_u = (W + 3) / 4;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const float ox = static_cast<float>(camera_.origin[0]),
              oy = static_cast<float>(camera_.origin[1]),
              oz = static_cast<float>(camera_.origin[2]);
  const RayTables rays{{ray_col_.data(), ray_col_.data() + W, ray_col_.data() + 2 * W},
                       {ray_row_.data(), ray_row_.data() + H, ray_row_.data() + 2 * H},
                       {camera_.R[2], camera_.R[5], camera_.R[8]}};

  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[16];
  std::memset(&rh, 0, sizeof rh);  // hit fields of missed lanes stay determinate

  // 4x4 pixel tiles, one 16-ray packet each; lane l is pixel (u0 + l % 4, v0 + l / 4)
  for (int v0 = tile_v0; v0 < v_end; v0 += 4)
    for (int u0 = tile_u0; u0 < u_end; u0 += 4) {
      const bool full = u0 + 4 <= W && v0 + 4 <= H;
      // directions: (R[3c] a + R[3c+1] b) + R[3c+2] in double, as ray_direction, then float
      tile_directions(rh.ray, valid, rays, u0, v0, W, H);
      reset_packet(rh, ox, oy, oz);
      // the shelf's hit (cached per pixel) bounds the objects' traversal, and a nearer object
      // hit replaces it
      start_at_shelf(rh, shelf, shelf_id, valid, u0, v0, W);
      if (object_tiles_[static_cast<size_t>(v0 / 4) * tiles_u + u0 / 4])
        rtcIntersect16(valid, scene, &context, &rh);

      PacketOutputs o;
      packet_depth_and_lut_index(rh, objects_id, shelf_id, o);
      if (with_shade) packet_shade(rh, o);
      if (full)
        write_full_tile(sink, u0, v0, o);
      else
        write_edge_tile(sink, u0, v0, valid, o);
    }
}

void colorize(const SceneModel& model, const Frame& f, std::vector<uint8_t>& rgb) {
  const size_t pixels = static_cast<size_t>(f.width) * f.height;
  rgb.assign(3 * pixels, 0);
  for (size_t p = 0; p < pixels; ++p) {
    std::array<uint8_t, 3> base{20, 20, 28};
    if (f.seg[p] == kSegShelf) base = {215, 210, 200};
    if (f.seg[p] >= kSegObjectBase) base = model.color[f.seg[p] - kSegObjectBase];
    const float s = f.shade.empty() || f.seg[p] == kSegBackground ? 1.0f : f.shade[p];
    for (int c = 0; c < 3; ++c) rgb[3 * p + c] = static_cast<uint8_t>(std::lround(base[c] * s));
  }
}

PixelRect object_pixel_rect(const SceneModel& model, const SceneState& state, size_t i) {
  const std::vector<Vec2> fp = world_footprint(model, state, i);
  const PixelRect r =
      prism_screen_rect(PinholeCamera(model.camera), {fp.data(), fp.size()}, model.height[i]);
  const Camera& k = model.camera;
  return {std::max(0, r.u0 - 4), std::max(0, r.v0 - 4), std::min(k.width, r.u1 + 4),
          std::min(k.height, r.v1 + 4)};
}

int target_alone_pixels(const SceneModel& model, const SceneState& state) {
  const PinholeCamera cam(model.camera);
  const std::vector<Vec2> fp = world_footprint(model, state, static_cast<size_t>(model.target));
  const PolygonView view{fp.data(), fp.size()};
  const PixelRect rect = prism_screen_rect(cam, view, model.height[model.target]);
  std::vector<float> depth;
  render_prism_depth(cam, make_prism(view, model.height[model.target]), rect, depth);
  int count = 0;
  for (float d : depth) count += d > 0;
  return count;
}

double target_visible_fraction(const SceneModel& model, const SceneState& state, const Frame& f) {
  const int alone = target_alone_pixels(model, state);
  if (alone == 0) return 0.0;
  const uint8_t id = seg_id_of_object(model.target);
  int visible = 0;
  for (uint8_t s : f.seg) visible += s == id;
  return static_cast<double>(visible) / alone;
}

}  // namespace laxray
