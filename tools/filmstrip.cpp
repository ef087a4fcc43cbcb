#include "laxray/tools/filmstrip.hpp"

#include "laxray/base/camera.hpp"

namespace laxray {

// one filmstrip column: colour image with the blade and push arrow over the depth image with
// P_t (yellow), P'_{t-1} (blue) and P'_t (white) along its bottom (paper Fig. 6)
Image8 filmstrip_column(const Camera& camera, const StepFrame& f) {
  const int W = camera.width, H = camera.height;
  Image8 color{W, H, 3, f.rgb};
  if (f.has_action) {
    const PinholeCamera cam(camera);
    const double* q = f.action.q_shelf;
    const double tip[3] = {q[0] + f.action.distance, q[1], q[2]};
    const double top[3] = {q[0], q[1] + 0.06, q[2]};
    double u0, v0, u1, v1, ut, vt;
    if (cam.project(q, u0, v0) && cam.project(tip, u1, v1) && cam.project(top, ut, vt)) {
      const Rgb green{40, 255, 80};
      draw_line(color, u0, v0, ut, vt, green, 3);  // the blade
      draw_line(color, u0, vt, u1, vt, green, 1);  // the push
      const double s = u1 > u0 ? -4 : 4;
      draw_line(color, u1, vt, u1 + s, vt - 3, green, 1);
      draw_line(color, u1, vt, u1 + s, vt + 3, green, 1);
    }
  }
  Image8 depth = depth_to_image(f.depth, W, H);
  std::vector<std::vector<double>> curves;
  std::vector<Rgb> colors;
  if (!f.p1d.empty()) {
    curves = {f.p1d, f.history_before.empty() ? f.p1d : f.history_before, f.history_after};
    colors = {{255, 220, 0}, {60, 140, 255}, {255, 255, 255}};
  }
  const Image8 strip =
      plot_strip(W, 48, curves, colors.empty() ? std::vector<Rgb>{{0, 0, 0}} : colors);
  return stack_vertical({color, depth, strip}, 2);
}

}  // namespace laxray
