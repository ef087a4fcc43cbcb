#pragma once
// Embree renderer: depth, segmentation and colour of a shelf scene seen from its camera.
// One Embree device per process. A Renderer owns one Embree scene: all objects merged into one
// triangle mesh whose vertices are rewritten per state, so updating to a new rollout state is a
// vertex copy plus a cheap rebuild. The static shelf's hits are traced once per (shelf, camera)
// and shared; every ray starts from its pixel's shelf hit. A Renderer is used by one thread
// at a time; different threads use different Renderers.
#include <cstdint>
#include <memory>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/engine/scene.hpp"

namespace laxray {

// segmentation ids
constexpr uint8_t kSegBackground = 0;  // no surface hit (outside the shelf)
constexpr uint8_t kSegShelf = 1;       // any shelf board
constexpr uint8_t kSegObjectBase = 2;  // object i has id 2 + i
inline uint8_t seg_id_of_object(int i) {
  return static_cast<uint8_t>(kSegObjectBase + i);
}

// the images of one observation
struct ShelfHits;  // renderer.cpp

struct Frame {
  int width = 0, height = 0;
  std::vector<float> depth;  // (height x width) camera z in metres, 0 = no return
  std::vector<uint8_t> seg;  // (height x width) segmentation ids above
  std::vector<float> shade;  // (height x width) Lambert factor in [0, 1] for colour images
};

class Renderer {
 public:
  explicit Renderer(const SceneModel& model);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // move the objects to a state (vertex update + scene commit)
  void set_state(const SceneState& state);
  // trace only the tiles an object's rectangle meets (default), or every tile: the reference
  // the default must equal bit for bit (tests); applies at the next set_state
  void set_skip_object_free_tiles(bool skip) { skip_object_free_tiles_ = skip; }
  // hide objects (e.g. the target, for the reference oracle); applies at the next set_state
  void set_hidden(int object, bool hidden);
  // trace every pixel with 4x4 ray packets
  void render(Frame& out, bool with_shade = false) const;
  // re-trace only the 4x4 tiles of render()'s grid that meet `rect` (same packets, so the same
  // pixels as a full render of this state); `out` must hold a full render (any state), no shade
  void render_region(Frame& out, const PixelRect& rect) const;
  // re-trace the 4x4 tiles of render()'s grid that meet any of `rects`, each tile once (the
  // pixels a push can change: the moved objects' old and new footprints); `out` must hold a full
  // render, with its shade image when `with_shade`. Returns the number of tiles traced.
  int render_regions(Frame& out, const std::vector<PixelRect>& rects,
                     bool with_shade = false) const;

  const SceneModel& model() const { return model_; }
  const PinholeCamera& camera() const { return camera_; }
  // the objects' Embree scene (an RTCScene) for benchmarks that trace it directly: owned by this
  // Renderer, current after set_state; not for use by simulator code. The shelf is not in it:
  // its hits are traced once per (shelf, camera) and each ray starts from them
  void* embree_scene() const { return scene_; }

 private:
  const SceneModel& model_;
  PinholeCamera camera_;
  // trace the 4x4 tiles starting at (tile_u0, tile_v0) (multiples of 4) up to (u_end, v_end)
  void trace_tiles(Frame& out, bool with_shade, int tile_u0, int tile_v0, int u_end,
                   int v_end) const;

  void* scene_ = nullptr;                        // RTCScene of the objects
  void* objects_ = nullptr;                      // RTCGeometry of the merged object mesh
  std::shared_ptr<const ShelfHits> shelf_hits_;  // every pixel's shelf hit (shared)
  unsigned objects_id_ = 1, shelf_id_ = 0;       // geometry ids (in their scenes)
  std::vector<uint32_t> vertex_offset_;          // (n_objects) first vertex of object i in the mesh
  std::vector<unsigned>
      triangles_;  // (n_triangles x 3) the object mesh's vertex indices (exact hits)
  // (2 + n_triangles) segmentation ids: [0] background, [1] shelf, [2 + t] object mesh triangle t
  std::vector<uint8_t> seg_lut_;
  std::vector<char> hidden_;  // (n_objects)
  // (tile rows x tile columns) 1 where a 4x4 tile may meet an object at the last set_state
  std::vector<uint8_t> object_tiles_;
  bool skip_object_free_tiles_ = true;
  void mark_object_tiles(const SceneState& state);
  // separable parts of camera_.ray_direction, so render() needs no division per ray:
  // direction component c of pixel (u, v) is ray_col_[c * width + u] + ray_row_[c * height + v]
  // + R[3c + 2] (one plane per component)
  std::vector<double> ray_col_;  // (3 x width) R[3c] * (u + 0.5 - cx) / fx
  std::vector<double> ray_row_;  // (3 x height) R[3c + 1] * (v + 0.5 - cy) / fy
};

// the pixels whose centre ray can meet object i at `state`: its prism's screen rectangle
// (prism_screen_rect, exact in double) with a 4-pixel margin for the float mesh and rays,
// inside the image
PixelRect object_pixel_rect(const SceneModel& model, const SceneState& state, size_t i);

// a new Embree scene (an RTCScene; release it with rtcReleaseScene) of the shelf boards alone,
// as the renderer traces them: for benchmarks that trace raw rays (shelf first, then
// Renderer::embree_scene from its hits)
void* new_embree_shelf_scene(const Shelf& shelf);

// colour image (height x width x 3, sRGB) from a frame: per-object colours, shelf light grey
void colorize(const SceneModel& model, const Frame& frame, std::vector<uint8_t>& rgb);

// visible target pixels / pixels of the target rendered alone (0 when the target projects
// onto no pixel)
double target_visible_fraction(const SceneModel& model, const SceneState& state,
                               const Frame& frame);
// pixels of the target rendered alone
int target_alone_pixels(const SceneModel& model, const SceneState& state);
// the frame's pixels of the target, and the fraction target_visible_fraction reports from them
// (0 when `alone` is 0): for callers that keep `alone` between frames (Env)
int target_frame_pixels(const SceneModel& model, const Frame& frame);
double visible_fraction_of(int visible, int alone);

}  // namespace laxray
