#include "laxray/perception/predict.hpp"

#include <string.h>  // memrchr (GNU)

#include <algorithm>
#include <cstring>

namespace laxray {

PixelRect label_box(const Observation& obs, uint8_t label) {
  const int W = obs.width(), H = obs.height();
  int u0 = W, v0 = H, u1 = 0, v1 = 0;
  for (int v = 0; v < H; ++v) {
    // memchr / memrchr: vectorised scans (this runs for every label DER-n pushes in a tree)
    const uint8_t* row = obs.labels.data() + static_cast<size_t>(v) * W;
    const void* first = std::memchr(row, label, static_cast<size_t>(W));
    if (!first) continue;
    const void* last = memrchr(row, label, static_cast<size_t>(W));
    u0 = std::min(u0, static_cast<int>(static_cast<const uint8_t*>(first) - row));
    u1 = std::max(u1, static_cast<int>(static_cast<const uint8_t*>(last) - row) + 1);
    v0 = std::min(v0, v);
    v1 = v + 1;
  }
  return u0 < u1 ? PixelRect{u0, v0, u1, v1} : PixelRect{};
}

Observation predict_after_push(const Observation& obs, const std::vector<float>& empty_depth,
                               const PushAction& a, PixelRect* changed) {
  Observation next = obs;
  predict_after_push_into(obs, empty_depth, a, nullptr, next, changed);
  return next;
}

void predict_after_push_into(const Observation& obs, const std::vector<float>& empty_depth,
                             const PushAction& a, const PixelRect* box, Observation& next,
                             PixelRect* changed) {
  const int W = obs.width();
  // the object's bounding box: nothing outside it and its shifted copy changes
  const PixelRect b = box ? *box : label_box(obs, a.label);
  const int u0 = b.u0, v0 = b.v0, u1 = b.u1, v1 = b.v1;
  if (changed) *changed = {0, 0, 0, 0};
  if (u0 >= u1) return;  // no such object in the image: nothing moves
  auto vacated = [&](size_t p) { return obs.labels[p] == a.label; };
  // fill what it uncovers, row by row: from a neighbouring object that is behind it, else
  // with the empty shelf
  for (int v = v0; v < v1; ++v) {
    const size_t row = static_cast<size_t>(v) * W;
    for (int u = u0; u < u1;) {
      if (!vacated(row + u)) {
        ++u;
        continue;
      }
      int end = u;
      while (end < W && vacated(row + end)) ++end;
      // the run [u, end) of uncovered pixels and the object depth at its sides
      float front = 1e30f;
      for (int k = u; k < end; ++k)
        if (obs.depth[row + k] > 0) front = std::min(front, obs.depth[row + k]);
      auto behind = [&](int k) {
        return k >= 0 && k < W && obs.labels[row + k] != kNoObject && !vacated(row + k) &&
               obs.depth[row + k] > front;
      };
      const bool left = behind(u - 1), right = behind(end);
      for (int k = u; k < end; ++k) {
        // the nearer side's object extends into the run; split the run when both sides qualify
        int src = -1;
        if (left && (!right || k - u < end - k))
          src = u - 1;
        else if (right)
          src = end;
        const size_t p = row + k;
        next.target_mask[p] = 0;
        if (src >= 0) {
          next.depth[p] = obs.depth[row + src];
          next.labels[p] = obs.labels[row + src];
        } else {
          next.depth[p] = empty_depth[p];
          next.labels[p] = kNoObject;
        }
      }
      u = end;
    }
  }
  // paste the object at its new place where it is in front of what is there
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      if (!vacated(p)) continue;
      const int nu = u + a.pixel_shift;
      if (nu < 0 || nu >= W) continue;
      const size_t q = static_cast<size_t>(v) * W + nu;
      const float d = obs.depth[p];
      if (next.depth[q] > 0 && next.depth[q] < d) continue;  // it passes behind something
      next.depth[q] = d;
      next.labels[q] = a.label;
      next.target_mask[q] = 0;
    }
  if (changed)
    *changed = {std::max(0, std::min(u0, u0 + a.pixel_shift)), v0,
                std::min(W, std::max(u1, u1 + a.pixel_shift)), v1};
}

}  // namespace laxray
