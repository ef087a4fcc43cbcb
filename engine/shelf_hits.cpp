// The static shelf: its boards as an Embree scene, and every pixel's hit on it for one camera,
// traced once and shared (embree_detail.hpp's cached_shelf_hits).
#include <cstring>

#include "laxray/engine/embree_detail.hpp"
#include "laxray/engine/renderer.hpp"

namespace laxray {

namespace {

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

// the shelf boards: two sides, back, floor, top (they overlap at the edges, which is harmless)
struct ShelfMesh {
  std::vector<float> v;     // (n_vertices x 3)
  std::vector<unsigned> t;  // (n_triangles x 3)
};
ShelfMesh shelf_mesh(const Shelf& s) {
  const float W = static_cast<float>(s.width / 2), D = static_cast<float>(s.depth),
              H = static_cast<float>(s.height), T = static_cast<float>(s.wall_thickness);
  ShelfMesh m;
  const float boards[5][6] = {{-W - T, -T, 0, -W, H + T, D + T},
                              {W, -T, 0, W + T, H + T, D + T},
                              {-W - T, -T, D, W + T, H + T, D + T},
                              {-W - T, -T, 0, W + T, 0, D + T},
                              {-W - T, H, 0, W + T, H + T, D + T}};
  for (const auto& b : boards) add_box(m.v, m.t, b, b + 3);
  return m;
}

// the boards as one triangle geometry
RTCGeometry shelf_geometry(RTCDevice device, const ShelfMesh& m) {
  RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  std::memcpy(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                      3 * sizeof(float), m.v.size() / 3),
              m.v.data(), m.v.size() * sizeof(float));
  std::memcpy(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                      3 * sizeof(unsigned), m.t.size() / 3),
              m.t.data(), m.t.size() * sizeof(unsigned));
  rtcCommitGeometry(g);
  return g;
}

RTCScene shelf_scene(const ShelfMesh& m) {
  RTCDevice device = embree_device();
  RTCScene scene = rtcNewScene(device);
  RTCGeometry g = shelf_geometry(device, m);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  rtcCommitScene(scene);
  return scene;
}

}  // namespace

void* new_embree_shelf_scene(const Shelf& shelf) {
  return shelf_scene(shelf_mesh(shelf));
}

namespace {

std::shared_ptr<const ShelfHits> trace_shelf_hits(const Shelf& shelf, const RayTables& rays,
                                                  const PinholeCamera& camera) {
  const FtzDazScope ftz_daz;
  const ShelfMesh m = shelf_mesh(shelf);
  const TriangleMesh mesh{m.v.data(), m.t.data()};
  RTCScene scene = shelf_scene(m);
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
      exact_hits(rh, valid, mesh, 0);  // the shelf is the scene's geometry 0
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
  return hits;
}

}  // namespace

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

}  // namespace laxray
