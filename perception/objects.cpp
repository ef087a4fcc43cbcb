#include "laxray/perception/objects.hpp"

#include <algorithm>
#include <cmath>

#include "laxray/base/camera.hpp"

namespace laxray {

const ObjectEstimate* SceneEstimate::find(uint8_t label) const {
  for (const ObjectEstimate& o : objects)
    if (o.label == label) return &o;
  return nullptr;
}

namespace {

void add_pixel(ObjectEstimate& e, const PinholeCamera& cam, int u, int v, float depth) {
  if (e.pixels == 0) {
    e.u_min = e.u_max = u;
    e.x_min = e.z_front = e.z_front_depth = INFINITY;
    e.x_max = -INFINITY;
    e.y_max = -INFINITY;
  }
  ++e.pixels;
  e.u_min = std::min(e.u_min, u);
  e.u_max = std::max(e.u_max, u);
  e.columns[static_cast<size_t>(u)] = 1;
  if (!(depth > 0)) return;  // missing depth: the pixel counts for the mask only
  double p[3];
  cam.back_project(u, v, depth, p);
  e.x_min = std::min(e.x_min, p[0]);
  e.x_max = std::max(e.x_max, p[0]);
  e.y_max = std::max(e.y_max, p[1]);
  e.z_front = std::min(e.z_front, p[2]);
  e.z_front_depth = std::min(e.z_front_depth, static_cast<double>(depth));
}

}  // namespace

SceneEstimate estimate_objects(const Observation& obs) {
  const PinholeCamera cam(obs.camera);
  const int W = obs.width(), H = obs.height();
  // objects indexed by label (at most 256), compacted afterwards in label order
  std::vector<ObjectEstimate> by_label(256);
  SceneEstimate est;
  est.target.columns.assign(static_cast<size_t>(W), 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      if (obs.target_mask[p]) {
        add_pixel(est.target, cam, u, v, obs.depth[p]);
      } else if (obs.labels[p] != kNoObject) {
        ObjectEstimate& e = by_label[obs.labels[p]];
        if (e.columns.empty()) e.columns.assign(static_cast<size_t>(W), 0);
        e.label = obs.labels[p];
        add_pixel(e, cam, u, v, obs.depth[p]);
      }
    }
  // pixel centres sit up to half a pixel inside the true silhouette: widen by that much
  auto widen = [&](ObjectEstimate& e) {
    const double half_pixel = 0.5 * e.z_front_depth / obs.camera.fx;
    e.x_min -= half_pixel;
    e.x_max += half_pixel;
  };
  for (ObjectEstimate& e : by_label) {
    if (e.pixels == 0) continue;
    if (!std::isfinite(e.x_min)) continue;  // no depth at all: nothing to reason with
    widen(e);
    e.z_back = e.z_front + (e.x_max - e.x_min);
    est.objects.push_back(std::move(e));
  }
  est.target_seen = est.target.pixels > 0 && std::isfinite(est.target.x_min);
  if (est.target_seen) {
    widen(est.target);
    est.target.z_back = est.target.z_front + obs.target.depth;
  }
  return est;
}

}  // namespace laxray
