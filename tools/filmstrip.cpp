#include "laxray/tools/filmstrip.hpp"

#include <cmath>

#include "laxray/base/camera.hpp"

namespace laxray {

namespace {

// the outline of a footprint at height y, projected (edges with an end behind the camera left
// out)
void draw_outline(const PinholeCamera& cam, const std::vector<Vec2>& fp, double y, Image8& image,
                  Rgb color, int width) {
  for (size_t k = 0; k < fp.size(); ++k) {
    const Vec2 a = fp[k], b = fp[(k + 1) % fp.size()];
    const double pa[3] = {a.x, y, a.z}, pb[3] = {b.x, y, b.z};
    double ua, va, ub, vb;
    if (cam.project(pa, ua, va) && cam.project(pb, ub, vb))
      draw_line(image, ua, va, ub, vb, color, width);
  }
}

Vec2 centre(const std::vector<Vec2>& fp) {
  Vec2 c;
  for (const Vec2& p : fp) c = c + p;
  return (1.0 / static_cast<double>(fp.size())) * c;
}

// a pick-and-place: the picked object's top outlined in orange, where it is set down in cyan
// (red when the action failed: nothing moved), an arrow from the one to the other
void draw_pick_place(const Camera& camera, const StepFrame& f, Image8& image) {
  if (f.pick_footprint.empty()) return;
  const PinholeCamera cam(camera);
  const Rgb orange{255, 150, 30}, cyan{40, 230, 255}, red{255, 40, 40};
  const Rgb place = f.outcome.empty() || f.outcome == "placed" ? cyan : red;
  draw_outline(cam, f.pick_footprint, f.pick_top, image, orange, 2);
  draw_outline(cam, f.place_footprint, f.place_top, image, place, 2);
  const Vec2 a = centre(f.pick_footprint), b = centre(f.place_footprint);
  const double pa[3] = {a.x, f.pick_top, a.z}, pb[3] = {b.x, f.place_top, b.z};
  double ua, va, ub, vb;
  if (!cam.project(pa, ua, va) || !cam.project(pb, ub, vb)) return;
  draw_line(image, ua, va, ub, vb, place, 1);
  // the arrow's head at the place
  const double du = ua - ub, dv = va - vb, len = std::sqrt(du * du + dv * dv);
  if (len < 1) return;
  const double eu = 6 * du / len, ev = 6 * dv / len;
  draw_line(image, ub, vb, ub + eu - 0.5 * ev, vb + ev + 0.5 * eu, place, 1);
  draw_line(image, ub, vb, ub + eu + 0.5 * ev, vb + ev - 0.5 * eu, place, 1);
}

}  // namespace

// one filmstrip column: colour image with the blade and push arrow over the depth image with
// P_t (yellow), P'_{t-1} (blue) and P'_t (white) along its bottom (paper Fig. 6)
Image8 filmstrip_column(const Camera& camera, const StepFrame& f) {
  const int W = camera.width, H = camera.height;
  Image8 color{W, H, 3, f.rgb};
  if (f.has_action && f.kind == ActionKind::kPickPlace) {
    draw_pick_place(camera, f, color);
  } else if (f.has_action) {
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
