// Renderer: analytic depths, segmentation ids, the target's visible fraction, PNG round trips.
#include <stdlib.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/engine/scene.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/image_io.hpp"

using namespace laxray;

namespace {

// Embree traces in float: depths agree with the analytic value to 1e-4 m
Approx depth_near(double v) {
  return Approx(v).epsilon(0).margin(1e-4);
}

// a per-test folder under /tmp, removed at the end
struct TempDir {
  std::string path;
  TempDir() {
    char name[] = "/tmp/laxray_render_XXXXXX";
    REQUIRE(::mkdtemp(name) != nullptr);
    path = name;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

struct Builder {
  Scene scene;
  int add(ObjectKind kind, double sx, double sz, double height, double x, double z,
          std::array<uint8_t, 3> color = {200, 60, 50}) {
    const int i =
        static_cast<int>(scene.model.add_object(kind, box_footprint(sx, sz), height, color));
    scene.state.x.push_back(x);
    scene.state.z.push_back(z);
    scene.state.yaw.push_back(0);
    return i;
  }
};

Frame render(const Scene& scene, bool shade = false) {
  Renderer r(scene.model);
  r.set_state(scene.state);
  Frame f;
  r.render(f, shade);
  return f;
}

size_t pixel(const Frame& f, int u, int v) {
  return static_cast<size_t>(v) * f.width + u;
}

// the pixel whose area holds the projection of a world point (default camera: no rotation)
void project(const Camera& c, double x, double y, double z, int& u, int& v) {
  const double X = x - c.position[0], Y = -(y - c.position[1]), Z = z - c.position[2];
  u = static_cast<int>(std::floor(c.fx * X / Z + c.cx));
  v = static_cast<int>(std::floor(c.fy * Y / Z + c.cy));
}

}  // namespace

// Default camera at (0, 0.10, -0.45), f = 190, c = 128: the ray through pixel (u, v) is
// (a, -b, 1) with a = (u + 0.5 - 128) / 190, b = (v + 0.5 - 128) / 190, and depth is its
// parameter. One low, deep box: x in [-0.1, 0.1], z in [0.15, 0.45], height 0.05.
TEST_CASE("render: depth equals the analytic value", "[render]") {
  Builder b;
  b.add(ObjectKind::kCuboid, 0.2, 0.3, 0.05, 0.0, 0.3);
  const Frame f = render(b.scene);
  REQUIRE(f.width == 256);
  REQUIRE(f.height == 256);
  REQUIRE(f.depth.size() == 256u * 256u);
  REQUIRE(f.seg.size() == 256u * 256u);
  // front face z = 0.15: depth 0.15 + 0.45; at v = 150 the ray is at y = 0.1 - 0.6 * 22.5/190
  CHECK(f.depth[pixel(f, 128, 150)] == depth_near(0.6));
  CHECK(f.seg[pixel(f, 128, 150)] == seg_id_of_object(0));
  // v = 140 passes over the front face (y = 0.0605) and meets the top y = 0.05 at
  // t = 0.05 / (12.5 / 190) = 0.76 (z = 0.31, on the top)
  CHECK(f.depth[pixel(f, 128, 140)] == depth_near(0.76));
  CHECK(f.seg[pixel(f, 128, 140)] == seg_id_of_object(0));
  // v = 160 meets the floor y = 0 at t = 0.1 / (32.5 / 190) before the box (z = 0.1346)
  CHECK(f.depth[pixel(f, 128, 160)] == depth_near(0.1 * 190 / 32.5));
  CHECK(f.seg[pixel(f, 128, 160)] == kSegShelf);
  // v = 100 rises over the box to the back board z = 0.56: depth 1.01
  CHECK(f.depth[pixel(f, 128, 100)] == depth_near(1.01));
  CHECK(f.seg[pixel(f, 128, 100)] == kSegShelf);
  // u = 40 meets the left board's inner face x = -0.25 at t = 0.25 / (87.5 / 190)
  CHECK(f.depth[pixel(f, 40, 128)] == depth_near(0.25 * 190 / 87.5));
  CHECK(f.seg[pixel(f, 40, 128)] == kSegShelf);
  // the corner pixel passes outside the shelf: no return
  CHECK(f.depth[pixel(f, 0, 0)] == 0.0f);
  CHECK(f.seg[pixel(f, 0, 0)] == kSegBackground);
  // every hit has a positive depth, every miss none
  for (size_t p = 0; p < f.depth.size(); ++p)
    REQUIRE((f.depth[p] > 0) == (f.seg[p] != kSegBackground));
}

// an image size that is not a multiple of the 4x4 packets, camera inside the shelf at
// (0, 0.1, 0.1) with f = 20, c = (15, 9)
TEST_CASE("render: partial ray packets and a custom camera", "[render]") {
  Builder b;
  b.add(ObjectKind::kCuboid, 0.05, 0.05, 0.05, 0.0, 0.5);
  Camera& c = b.scene.model.camera;
  c.width = 30;
  c.height = 18;
  c.fx = c.fy = 20;
  c.cx = 15;
  c.cy = 9;
  c.position = {0.0, 0.1, 0.1};
  const Frame f = render(b.scene);
  REQUIRE(f.width == 30);
  REQUIRE(f.height == 18);
  REQUIRE(f.depth.size() == 30u * 18u);
  // bottom-right pixel: ray (0.725, -0.425, 1) meets the floor at t = 0.1 / 0.425
  CHECK(f.depth[pixel(f, 29, 17)] == depth_near(0.1 / 0.425));
  // top-left pixel: ray (-0.725, 0.425, 1) meets the left board x = -0.25 at t = 0.25 / 0.725
  CHECK(f.depth[pixel(f, 0, 0)] == depth_near(0.25 / 0.725));
  CHECK(f.seg[pixel(f, 0, 0)] == kSegShelf);
}

// pitch and yaw: a camera at height 0.3 on the optical axis (c = 127.5 puts pixel 127's centre
// on it) pitched 30 degrees down meets the floor after 0.3 / sin 30 = 0.6, whatever the yaw
TEST_CASE("render: pitched and yawed camera", "[render]") {
  Builder b;
  b.add(ObjectKind::kCuboid, 0.05, 0.05, 0.05, 0.2, 0.5);
  Camera& c = b.scene.model.camera;
  c.cx = c.cy = 127.5;
  c.position = {0.0, 0.3, -0.45};
  c.pitch_deg = 30;
  for (double yaw : {0.0, 10.0, -10.0}) {
    c.yaw_deg = yaw;
    const Frame f = render(b.scene);
    CHECK(f.depth[pixel(f, 127, 127)] == depth_near(0.6));
    CHECK(f.seg[pixel(f, 127, 127)] == kSegShelf);
    // positive yaw turns the view to +x: the hit point's x has the sign of the yaw
    const PinholeCamera cam(c);
    double d[3];
    cam.ray_direction(127, 127, d);
    CHECK(d[0] * yaw >= 0);
    CHECK(d[0] == Approx(std::cos(M_PI / 6) * std::sin(yaw * M_PI / 180)).margin(1e-12));
    CHECK(d[1] == Approx(-0.5).margin(1e-12));
  }
}

// segmentation: 0 background, 1 shelf, 2 + i for object i
TEST_CASE("render: segmentation ids", "[render]") {
  Builder b;
  b.add(ObjectKind::kTarget, 0.06, 0.06, 0.1, -0.15, 0.2, {30, 200, 60});
  b.add(ObjectKind::kCuboid, 0.06, 0.06, 0.1, 0.0, 0.2, {60, 90, 200});
  b.add(ObjectKind::kCylinder, 0.06, 0.06, 0.1, 0.15, 0.2, {220, 160, 40});
  validate_scene(b.scene);
  const Frame f = render(b.scene);
  std::set<int> ids;
  for (uint8_t s : f.seg) ids.insert(s);
  CHECK(ids == std::set<int>{0, 1, 2, 3, 4});
  // the centre of each front face (z = 0.17) shows that object at depth 0.62
  for (int i = 0; i < 3; ++i) {
    int u, v;
    project(b.scene.model.camera, b.scene.state.x[i], 0.05, 0.17, u, v);
    CHECK(f.seg[pixel(f, u, v)] == 2 + i);
    CHECK(f.depth[pixel(f, u, v)] == depth_near(0.62));
  }
  // colours: object pixels carry the model's colour unshaded, the shelf its light grey
  std::vector<uint8_t> rgb;
  colorize(b.scene.model, f, rgb);
  REQUIRE(rgb.size() == 3 * f.seg.size());
  int u, v;
  project(b.scene.model.camera, 0.0, 0.05, 0.17, u, v);
  const size_t p = pixel(f, u, v);
  CHECK((int(rgb[3 * p]) == 60 && int(rgb[3 * p + 1]) == 90 && int(rgb[3 * p + 2]) == 200));
  const size_t shelf = pixel(f, 128, 100);
  REQUIRE(f.seg[shelf] == kSegShelf);
  CHECK((int(rgb[3 * shelf]) == 215 && int(rgb[3 * shelf + 1]) == 210 &&
         int(rgb[3 * shelf + 2]) == 200));
  // shading only darkens, and stays in [0.35, 1]
  const Frame fs = render(b.scene, true);
  REQUIRE(fs.shade.size() == fs.seg.size());
  std::vector<uint8_t> shaded;
  colorize(b.scene.model, fs, shaded);
  for (size_t q = 0; q < fs.seg.size(); ++q) {
    if (fs.seg[q] == kSegBackground) continue;
    REQUIRE(fs.shade[q] >= 0.35f - 1e-6f);
    REQUIRE(fs.shade[q] <= 1.0f + 1e-6f);
  }
  CHECK(shaded[3 * p + 2] <= 200);
  // a face facing the camera: shade 0.35 + 0.65 cos, cos = 1 / |(a, -b, 1)| for this pixel
  const double a = (u + 0.5 - 128) / 190, bb = (v + 0.5 - 128) / 190;
  CHECK(fs.shade[p] == Approx(0.35 + 0.65 / std::sqrt(1 + a * a + bb * bb)).margin(1e-5));
}

// visible fraction: 1 alone on the shelf, 0 behind a wider and taller box, in between when half
// covered, 0 when hidden
TEST_CASE("render: target visible fraction", "[render]") {
  SECTION("alone on an empty shelf") {
    for (double x : {-0.15, 0.0, 0.12}) {
      Builder b;
      b.add(ObjectKind::kTarget, 0.07, 0.07, 0.07, x, 0.3);
      const Frame f = render(b.scene);
      CHECK(target_visible_fraction(b.scene.model, b.scene.state, f) == 1.0);
      // the target alone covers the same pixels as in the full render
      int seen = 0;
      for (uint8_t s : f.seg) seen += s == seg_id_of_object(0);
      CHECK(seen == target_alone_pixels(b.scene.model, b.scene.state));
      CHECK(seen > 100);
    }
  }
  SECTION("behind a wider, taller box") {
    Builder b;
    b.add(ObjectKind::kTarget, 0.07, 0.07, 0.07, 0.0, 0.4);
    b.add(ObjectKind::kCuboid, 0.3, 0.05, 0.3, 0.0, 0.2);
    validate_scene(b.scene);
    const Frame f = render(b.scene);
    CHECK(target_visible_fraction(b.scene.model, b.scene.state, f) == 0.0);
    CHECK(target_alone_pixels(b.scene.model, b.scene.state) > 100);
  }
  SECTION("half covered") {
    Builder b;
    b.add(ObjectKind::kTarget, 0.07, 0.07, 0.07, 0.0, 0.4);
    b.add(ObjectKind::kCuboid, 0.1, 0.05, 0.3, -0.05, 0.2);  // covers x < 0 of the line of sight
    const Frame f = render(b.scene);
    const double v = target_visible_fraction(b.scene.model, b.scene.state, f);
    CHECK(v > 0.3);
    CHECK(v < 0.7);
  }
  SECTION("hidden target and outside the view") {
    Builder b;
    b.add(ObjectKind::kTarget, 0.07, 0.07, 0.07, 0.0, 0.3);
    Renderer r(b.scene.model);
    r.set_hidden(0, true);
    r.set_state(b.scene.state);
    Frame f;
    r.render(f);
    CHECK(target_visible_fraction(b.scene.model, b.scene.state, f) == 0.0);
    // unhide: visible again after the next set_state
    r.set_hidden(0, false);
    r.set_state(b.scene.state);
    r.render(f);
    CHECK(target_visible_fraction(b.scene.model, b.scene.state, f) == 1.0);
  }
}

// the double-precision prism tracer (used for the target alone) agrees with Embree
TEST_CASE("render: prism depth agrees with Embree", "[render]") {
  Builder b;
  b.scene.model.add_object(ObjectKind::kTarget, regular_polygon_footprint(0.04, 16), 0.15,
                           {30, 200, 60});
  b.scene.state = {{0.05}, {0.25}, {0.3}};
  const Frame f = render(b.scene);
  const PinholeCamera cam(b.scene.model.camera);
  const std::vector<Vec2> fp = world_footprint(b.scene.model, b.scene.state, 0);
  const PixelRect rect = prism_screen_rect(cam, {fp.data(), fp.size()}, 0.15);
  REQUIRE_FALSE(rect.empty());
  std::vector<float> depth;
  render_prism_depth(cam, make_prism({fp.data(), fp.size()}, 0.15), rect, depth);
  int both = 0, mismatched = 0;
  for (int v = 0; v < f.height; ++v)
    for (int u = 0; u < f.width; ++u) {
      const bool target = f.seg[pixel(f, u, v)] == seg_id_of_object(0);
      const bool in_rect = u >= rect.u0 && u < rect.u1 && v >= rect.v0 && v < rect.v1;
      // every target pixel lies inside the screen rectangle
      REQUIRE((!target || in_rect));
      if (!in_rect) continue;
      const float d = depth[static_cast<size_t>(v - rect.v0) * (rect.u1 - rect.u0) + (u - rect.u0)];
      if (target != (d > 0)) ++mismatched;
      if (target && d > 0) {
        ++both;
        REQUIRE(f.depth[pixel(f, u, v)] == depth_near(d));
      }
    }
  CHECK(both > 200);
  CHECK(mismatched == 0);
}

// a moved object moves in the image: set_state rewrites the vertices
TEST_CASE("render: set_state moves objects", "[render]") {
  Builder b;
  b.add(ObjectKind::kCuboid, 0.04, 0.04, 0.1, -0.15, 0.2);
  Renderer r(b.scene.model);
  r.set_state(b.scene.state);
  Frame f0, f1;
  r.render(f0);
  SceneState s = b.scene.state;
  s.x[0] = 0.15;
  r.set_state(s);
  r.render(f1);
  int u0, v0, u1, v1;
  project(b.scene.model.camera, -0.15, 0.05, 0.18, u0, v0);
  project(b.scene.model.camera, 0.15, 0.05, 0.18, u1, v1);
  CHECK(f0.seg[pixel(f0, u0, v0)] == 2);
  CHECK(f0.seg[pixel(f0, u1, v1)] == kSegShelf);
  CHECK(f1.seg[pixel(f1, u0, v0)] == kSegShelf);
  CHECK(f1.seg[pixel(f1, u1, v1)] == 2);
}

// depth PNGs hold millimetres: values come back rounded to 1 mm, 0 stays "no return"
TEST_CASE("image_io: depth PNG round trip", "[render][png]") {
  TempDir dir;
  const std::string path = dir.path + "/depth.png";
  const std::vector<float> depth = {0.0f,    0.6f,    0.7614f,  1.0105f,
                                    0.0004f, 0.0006f, 12.3456f, 65.535f};
  write_depth_png(path, depth, 4, 2);
  int w = 0, h = 0;
  const std::vector<float> back = read_depth_png(path, w, h);
  CHECK(w == 4);
  CHECK(h == 2);
  REQUIRE(back.size() == depth.size());
  for (size_t i = 0; i < depth.size(); ++i)
    CHECK(back[i] == Approx(std::round(double(depth[i]) * 1000) / 1000).epsilon(0).margin(1e-5));
  CHECK(back[0] == 0.0f);
  CHECK(back[4] == 0.0f);  // 0.4 mm rounds to no return
  // out of the 16-bit millimetre range, negative: errors, and no file is left
  CHECK_THROWS_AS(write_depth_png(dir.path + "/far.png", {66.0f}, 1, 1), Error);
  CHECK_THROWS_AS(write_depth_png(dir.path + "/neg.png", {-0.01f}, 1, 1), Error);
  CHECK_THROWS_AS(write_depth_png(dir.path + "/nan.png", {std::nanf("")}, 1, 1), Error);
  CHECK_FALSE(std::filesystem::exists(dir.path + "/far.png"));
  // an 8-bit PNG is not a depth image; a missing file names itself
  write_png8(dir.path + "/grey.png", {2, 1, 1, {1, 2}});
  CHECK_THROWS_WITH(read_depth_png(dir.path + "/grey.png", w, h), Catch::Contains("16-bit"));
  CHECK_THROWS_WITH(read_depth_png(dir.path + "/missing.png", w, h),
                    Catch::Contains("missing.png"));
  // a full rendered frame survives at mm resolution
  Builder b;
  b.add(ObjectKind::kCuboid, 0.2, 0.3, 0.05, 0.0, 0.3);
  const Frame f = render(b.scene);
  write_depth_png(dir.path + "/frame.png", f.depth, f.width, f.height);
  const std::vector<float> fb = read_depth_png(dir.path + "/frame.png", w, h);
  REQUIRE(fb.size() == f.depth.size());
  for (size_t i = 0; i < fb.size(); ++i) REQUIRE(std::abs(fb[i] - f.depth[i]) <= 0.0005f + 1e-6f);
}

// our PNG encoder, read back by stb: grey, RGB, and the header fields
TEST_CASE("image_io: encode_png read back by read_png8", "[render][png]") {
  TempDir dir;
  const int w = 7, h = 5;
  std::vector<uint8_t> rgb(static_cast<size_t>(w) * h * 3), grey(static_cast<size_t>(w) * h);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<uint8_t>((i * 37 + 11) % 256);
  for (size_t i = 0; i < grey.size(); ++i) grey[i] = static_cast<uint8_t>(i * 7);

  const std::string png = encode_png(rgb.data(), w, h, 3, 8);
  REQUIRE(png.size() > 33);
  CHECK(png.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
  CHECK(png.substr(12, 4) == "IHDR");
  CHECK(static_cast<uint8_t>(png[19]) == w);  // width, big-endian, low byte
  CHECK(static_cast<uint8_t>(png[23]) == h);
  CHECK(static_cast<uint8_t>(png[24]) == 8);  // bit depth
  CHECK(static_cast<uint8_t>(png[25]) == 2);  // colour type RGB
  write_file_atomic(dir.path + "/rgb.png", png);
  const Image8 back = read_png8(dir.path + "/rgb.png", 3);
  CHECK(back.width == w);
  CHECK(back.height == h);
  CHECK(back.channels == 3);
  CHECK(back.data == rgb);

  write_png8(dir.path + "/grey.png", {w, h, 1, grey});
  const Image8 g = read_png8(dir.path + "/grey.png", 1);
  CHECK(g.data == grey);
  CHECK_THROWS_AS(encode_png(grey.data(), 0, h, 1, 8), Error);
  CHECK_THROWS_AS(encode_png(grey.data(), w, h, 2, 8), Error);
  CHECK_THROWS_WITH(read_png8(dir.path + "/nope.png", 1), Catch::Contains("nope.png"));
}
