#include "engine/renderer.hpp"

#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <string>

#include "engine/error.hpp"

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
void add_box(std::vector<float>& v, std::vector<unsigned>& t, const float lo[3], const float hi[3]) {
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

}  // namespace

Renderer::Renderer(const SceneModel& model) : model_(model), camera_(model.camera) {
  RTCDevice device = embree_device();
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_DYNAMIC);
  rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_LOW);
  scene_ = scene;

  // shelf boards: two sides, back, floor, top (they overlap at the edges, which is harmless)
  {
    const Shelf& s = model.shelf;
    const float W = static_cast<float>(s.width / 2), D = static_cast<float>(s.depth),
                H = static_cast<float>(s.height), T = static_cast<float>(s.wall_thickness);
    std::vector<float> v;
    std::vector<unsigned> t;
    const float boards[5][6] = {{-W - T, -T, 0, -W, H + T, D + T}, {W, -T, 0, W + T, H + T, D + T},
                                {-W - T, -T, D, W + T, H + T, D + T}, {-W - T, -T, 0, W + T, 0, D + T},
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
    shelf_id_ = rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
  }

  // object prisms: 2n vertices (bottom ring, top ring), n-2 triangles per cap, 2n per side
  std::vector<unsigned> tris;
  unsigned vertices = 0;
  for (size_t i = 0; i < model.object_count(); ++i) {
    const unsigned n = model.footprint_count[i], b = vertices;
    vertex_offset_.push_back(b);
    for (unsigned k = 1; k + 1 < n; ++k) {
      tris.insert(tris.end(), {b, b + k + 1, b + k});          // bottom
      tris.insert(tris.end(), {b + n, b + n + k, b + n + k + 1});  // top
    }
    for (unsigned k = 0; k < n; ++k) {
      const unsigned k1 = (k + 1) % n;
      tris.insert(tris.end(), {b + k, b + k1, b + n + k1});
      tris.insert(tris.end(), {b + k, b + n + k1, b + n + k});
    }
    while (triangle_object_.size() < tris.size() / 3) triangle_object_.push_back(static_cast<int>(i));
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
  objects_id_ = rtcAttachGeometry(scene, g);
}

Renderer::~Renderer() {
  rtcReleaseGeometry(static_cast<RTCGeometry>(objects_));
  rtcReleaseScene(static_cast<RTCScene>(scene_));
}

void Renderer::set_hidden(int object, bool hidden) { hidden_.at(static_cast<size_t>(object)) = hidden; }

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
}

void Renderer::render(Frame& out, bool with_shade) const {
  set_ftz_daz();
  const Camera& k = camera_.intrinsics;
  out.width = k.width;
  out.height = k.height;
  const size_t pixels = static_cast<size_t>(k.width) * k.height;
  out.depth.assign(pixels, 0.0f);
  out.seg.assign(pixels, kSegBackground);
  if (with_shade) out.shade.assign(pixels, 0.0f);
  RTCScene scene = static_cast<RTCScene>(scene_);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const float ox = static_cast<float>(camera_.origin[0]), oy = static_cast<float>(camera_.origin[1]),
              oz = static_cast<float>(camera_.origin[2]);

  // 4x4 pixel tiles, one 16-ray packet each
  for (int v0 = 0; v0 < k.height; v0 += 4)
    for (int u0 = 0; u0 < k.width; u0 += 4) {
      alignas(64) RTCRayHit16 rh;
      alignas(64) int valid[16];
      for (int l = 0; l < 16; ++l) {
        const int u = u0 + (l & 3), v = v0 + (l >> 2);
        valid[l] = (u < k.width && v < k.height) ? -1 : 0;
        double d[3];
        camera_.ray_direction(u, v, d);
        rh.ray.org_x[l] = ox;
        rh.ray.org_y[l] = oy;
        rh.ray.org_z[l] = oz;
        rh.ray.dir_x[l] = static_cast<float>(d[0]);
        rh.ray.dir_y[l] = static_cast<float>(d[1]);
        rh.ray.dir_z[l] = static_cast<float>(d[2]);
        rh.ray.tnear[l] = 0.0f;
        rh.ray.tfar[l] = INFINITY;
        rh.ray.mask[l] = 0xFFFFFFFF;
        rh.ray.time[l] = 0.0f;
        rh.ray.flags[l] = 0;
        rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene, &context, &rh);
      for (int l = 0; l < 16; ++l) {
        if (!valid[l] || rh.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID) continue;
        const size_t p = static_cast<size_t>(v0 + (l >> 2)) * k.width + (u0 + (l & 3));
        out.depth[p] = rh.ray.tfar[l];
        out.seg[p] = rh.hit.geomID[l] == shelf_id_
                         ? kSegShelf
                         : seg_id_of_object(triangle_object_[rh.hit.primID[l]]);
        if (with_shade) {
          // |cos| between the ray and the geometric normal, with some ambient light
          const float nx = rh.hit.Ng_x[l], ny = rh.hit.Ng_y[l], nz = rh.hit.Ng_z[l];
          const float dx = rh.ray.dir_x[l], dy = rh.ray.dir_y[l], dz = rh.ray.dir_z[l];
          const float c = std::abs(nx * dx + ny * dy + nz * dz) /
                          std::sqrt((nx * nx + ny * ny + nz * nz) * (dx * dx + dy * dy + dz * dz));
          out.shade[p] = 0.35f + 0.65f * c;
        }
      }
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
