#include "policies/predict.hpp"

namespace laxray {

Observation predict_after_push(const Observation& obs, const std::vector<float>& empty_depth,
                               const PushAction& a) {
  const int W = obs.width(), H = obs.height();
  Observation next = obs;
  std::vector<uint8_t> vacated(obs.pixels(), 0);
  // lift the object out of the image
  for (size_t p = 0; p < obs.pixels(); ++p)
    if (obs.labels[p] == a.label) vacated[p] = 1;
  // fill what it uncovered, row by row: from a neighbouring object that is behind it, else
  // with the empty shelf
  for (int v = 0; v < H; ++v) {
    const size_t row = static_cast<size_t>(v) * W;
    for (int u = 0; u < W;) {
      if (!vacated[row + u]) {
        ++u;
        continue;
      }
      int end = u;
      while (end < W && vacated[row + end]) ++end;
      // the run [u, end) of uncovered pixels and the object depth at its sides
      float front = 1e30f;
      for (int k = u; k < end; ++k)
        if (obs.depth[row + k] > 0) front = std::min(front, obs.depth[row + k]);
      auto behind = [&](int k) {
        return k >= 0 && k < W && obs.labels[row + k] != kNoObject && !vacated[row + k] &&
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
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const size_t p = static_cast<size_t>(v) * W + u;
      if (!vacated[p]) continue;
      const int nu = u + a.pixel_shift;
      if (nu < 0 || nu >= W) continue;
      const size_t q = static_cast<size_t>(v) * W + nu;
      const float d = obs.depth[p];
      if (next.depth[q] > 0 && next.depth[q] < d) continue;  // it passes behind something
      next.depth[q] = d;
      next.labels[q] = a.label;
      next.target_mask[q] = 0;
    }
  return next;
}

}  // namespace laxray
