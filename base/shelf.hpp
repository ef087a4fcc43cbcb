#pragma once
// What a robot knows without looking: the shelf's geometry, its camera, and the target's shape.
// Shared by the simulator and by perception/policies (which must not see simulator state).
// Frames are described in engine/scene.hpp.
#include <array>

namespace laxray {

struct Shelf {
  double width = 0.50;           // interior, along x (m)
  double depth = 0.56;           // interior, along z (m)
  double height = 0.40;          // interior, along y (m)
  double wall_thickness = 0.02;  // side, back, floor and top boards (m)
};

struct Camera {
  int width = 256, height = 256;  // image size (pixels)
  double fx = 190, fy = 190;      // focal lengths (pixels)
  double cx = 128, cy = 128;      // principal point (pixels; pixel centres at i + 0.5)
  std::array<double, 3> position = {0.0, 0.10, -0.45};  // shelf frame (m)
  double yaw_deg = 0;    // rotation about the shelf's y axis (positive turns the view to +x)
  double pitch_deg = 0;  // rotation about the camera's x axis (positive looks down)
};

inline bool operator==(const Shelf& a, const Shelf& b) {
  return a.width == b.width && a.depth == b.depth && a.height == b.height &&
         a.wall_thickness == b.wall_thickness;
}
inline bool operator==(const Camera& a, const Camera& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.position == b.position && a.yaw_deg == b.yaw_deg &&
         a.pitch_deg == b.pitch_deg;
}

// the world-from-camera rotation (row-major 3x3) of a camera's yaw and pitch
std::array<double, 9> camera_rotation(const Camera& camera);

// The five cuboid targets used by the perception work. The aspect ratio is height : width of
// the target's silhouette seen from the camera (width = lateral extent; its depth along z equals
// its width). Every target keeps the frontal area of the paper's 0.07 m cube:
// width = 0.07 / sqrt(r), height = 0.07 * sqrt(r); r = 1 is the 0.07 m cube.
struct TargetShape {
  double width = 0.07, depth = 0.07, height = 0.07;
};
TargetShape target_for_aspect_ratio(double height_over_width);
extern const double kTargetAspectRatios[5];  // 0.5, 1, 2, 3, 4

}  // namespace laxray
