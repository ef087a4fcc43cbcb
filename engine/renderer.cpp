#include "laxray/engine/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>

#include "laxray/base/error.hpp"
#include "laxray/engine/embree_detail.hpp"

namespace laxray {

namespace {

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
  triangles_ = tris;
  objects_ = g;
  rtcAttachGeometryByID(scene, g, objects_id_);

  // the per-column and per-row products of ray_direction (same operations, same rounding,
  // under the FTZ/DAZ mode that render() uses; the caller's mode is restored)
  {
    const FtzDazScope ftz_daz;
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
      for (int c = 0; c < 3; ++c)
        ray_row_[static_cast<size_t>(c) * k.height + v] = R[3 * c + 1] * b;
    }
  }
  const Camera& k = camera_.intrinsics;
  const int W = k.width, H = k.height;
  const RayTables rays{{ray_col_.data(), ray_col_.data() + W, ray_col_.data() + 2 * W},
                       {ray_row_.data(), ray_row_.data() + H, ray_row_.data() + 2 * H},
                       {camera_.R[2], camera_.R[5], camera_.R[8]}};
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
    const double drop = hidden_[i] ? -1e3 : base_height(model_, state, i);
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
  const FtzDazScope ftz_daz;  // the caller's mode comes back on return
  const Camera& k = camera_.intrinsics;
  const int W = k.width, H = k.height;
  // where the packets' pixels go (no shade image without shading)
  float* const shade = with_shade ? out.shade.data() : nullptr;
  const TileSink sink{out.depth.data(), out.seg.data(), shade, seg_lut_.data(), W, with_shade};
  const unsigned shelf_id = shelf_id_, objects_id = objects_id_;

  RTCScene scene = static_cast<RTCScene>(scene_);
  const ShelfHits& shelf = *shelf_hits_;
  const TriangleMesh mesh{static_cast<const float*>(rtcGetGeometryBufferData(
                              static_cast<RTCGeometry>(objects_), RTC_BUFFER_TYPE_VERTEX, 0)),
                          triangles_.data()};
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
      if (object_tiles_[static_cast<size_t>(v0 / 4) * tiles_u + u0 / 4]) {
        rtcIntersect16(valid, scene, &context, &rh);
        exact_hits(rh, valid, mesh, objects_id);
      }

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
  const PixelRect r = prism_screen_rect(PinholeCamera(model.camera), {fp.data(), fp.size()},
                                        model.height[i], base_height(model, state, i));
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

int target_frame_pixels(const SceneModel& model, const Frame& f) {
  const uint8_t id = seg_id_of_object(model.target);
  int visible = 0;
  for (uint8_t s : f.seg) visible += s == id;
  return visible;
}

double visible_fraction_of(int visible, int alone) {
  return alone == 0 ? 0.0 : static_cast<double>(visible) / alone;
}

double target_visible_fraction(const SceneModel& model, const SceneState& state, const Frame& f) {
  const int alone = target_alone_pixels(model, state);
  return alone == 0 ? 0.0 : visible_fraction_of(target_frame_pixels(model, f), alone);
}

}  // namespace laxray
