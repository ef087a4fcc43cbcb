#include "laxray/tools/plot.hpp"

#include <algorithm>
#include <cmath>

namespace laxray {

namespace {

void put(Image8& img, int u, int v, Rgb c) {
  if (u < 0 || v < 0 || u >= img.width || v >= img.height) return;
  uint8_t* p = img.data.data() + 3 * (static_cast<size_t>(v) * img.width + u);
  p[0] = c[0];
  p[1] = c[1];
  p[2] = c[2];
}

Image8 blank(int w, int h, Rgb c = {0, 0, 0}) {
  Image8 img{w, h, 3, std::vector<uint8_t>(static_cast<size_t>(w) * h * 3)};
  for (size_t p = 0; p < static_cast<size_t>(w) * h; ++p)
    for (int k = 0; k < 3; ++k) img.data[3 * p + k] = c[k];
  return img;
}

}  // namespace

Image8 depth_to_image(const std::vector<float>& depth, int w, int h) {
  float lo = INFINITY, hi = 0;
  for (float d : depth)
    if (d > 0) {
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
  Image8 img = blank(w, h);
  for (size_t p = 0; p < depth.size(); ++p) {
    if (!(depth[p] > 0)) continue;
    const float s = hi > lo ? (hi - depth[p]) / (hi - lo) : 1.0f;
    const uint8_t g = static_cast<uint8_t>(std::lround(40 + 200 * s));
    img.data[3 * p] = img.data[3 * p + 1] = img.data[3 * p + 2] = g;
  }
  return img;
}

void overlay_heat(Image8& img, const std::vector<double>& map) {
  double hi = 0;
  for (double m : map) hi = std::max(hi, m);
  if (!(hi > 0)) return;
  for (size_t p = 0; p < map.size(); ++p) {
    const double a = 0.75 * std::sqrt(map[p] / hi);
    const double heat[3] = {255, 220, 0};
    for (int k = 0; k < 3; ++k)
      img.data[3 * p + k] =
          static_cast<uint8_t>(std::lround((1 - a) * img.data[3 * p + k] + a * heat[k]));
  }
}

Image8 stack_vertical(const std::vector<Image8>& parts, int gap) {
  int w = 0, h = 0;
  for (const Image8& p : parts) {
    w = std::max(w, p.width);
    h += p.height + gap;
  }
  Image8 out = blank(w, std::max(1, h - gap), {255, 255, 255});
  int y = 0;
  for (const Image8& p : parts) {
    for (int v = 0; v < p.height; ++v)
      std::copy_n(p.data.data() + static_cast<size_t>(v) * p.width * 3, p.width * 3,
                  out.data.data() + static_cast<size_t>(y + v) * w * 3);
    y += p.height + gap;
  }
  return out;
}

Image8 stack_horizontal(const std::vector<Image8>& parts, int gap) {
  int w = 0, h = 0;
  for (const Image8& p : parts) {
    h = std::max(h, p.height);
    w += p.width + gap;
  }
  Image8 out = blank(std::max(1, w - gap), h, {255, 255, 255});
  int x = 0;
  for (const Image8& p : parts) {
    for (int v = 0; v < p.height; ++v)
      std::copy_n(p.data.data() + static_cast<size_t>(v) * p.width * 3, p.width * 3,
                  out.data.data() + (static_cast<size_t>(v) * out.width + x) * 3);
    x += p.width + gap;
  }
  return out;
}

Image8 plot_strip(int w, int h, const std::vector<std::vector<double>>& curves,
                  const std::vector<Rgb>& colors) {
  Image8 img = blank(w, h, {16, 16, 24});
  double hi = 0;
  for (const auto& c : curves)
    for (double v : c) hi = std::max(hi, v);
  if (!(hi > 0)) return img;
  for (size_t k = 0; k < curves.size(); ++k) {
    const auto& c = curves[k];
    for (int u = 0; u + 1 < static_cast<int>(c.size()) && u + 1 < w; ++u)
      draw_line(img, u, (h - 2) * (1 - c[u] / hi) + 1, u + 1, (h - 2) * (1 - c[u + 1] / hi) + 1,
                colors[k % colors.size()]);
  }
  return img;
}

void draw_line(Image8& img, double x0, double y0, double x1, double y1, Rgb c, int thickness) {
  const int steps = static_cast<int>(std::ceil(std::max(std::abs(x1 - x0), std::abs(y1 - y0)))) + 1;
  const int r = thickness / 2;
  for (int s = 0; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    const int u = static_cast<int>(std::lround(x0 + t * (x1 - x0)));
    const int v = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
    for (int dv = -r; dv <= r; ++dv)
      for (int du = -r; du <= r; ++du) put(img, u + du, v + dv, c);
  }
}

void fill_rect(Image8& img, int u0, int v0, int u1, int v1, Rgb c) {
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u) put(img, u, v, c);
}

}  // namespace laxray
