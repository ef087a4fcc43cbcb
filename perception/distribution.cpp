#include "laxray/perception/distribution.hpp"

#include <algorithm>
#include <cmath>

namespace laxray {

std::vector<double> collapse_columns(const std::vector<double>& p2d, int width, int height) {
  std::vector<double> p(static_cast<size_t>(width), 0.0);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) p[u] += p2d[static_cast<size_t>(v) * width + u];
  return p;
}

std::vector<double> history_update(const std::vector<double>& previous,
                                   const std::vector<double>& current) {
  if (previous.empty()) return current;
  std::vector<double> out(current.size());
  double mass = 0;
  for (size_t i = 0; i < current.size(); ++i) {
    out[i] = std::min(previous[i], current[i]);
    mass += out[i];
  }
  return mass > 0 ? out : current;
}

std::vector<double> history_min(const std::vector<double>& previous,
                                const std::vector<double>& current) {
  if (previous.empty()) return current;
  std::vector<double> out(current.size());
  for (size_t i = 0; i < current.size(); ++i) out[i] = std::min(previous[i], current[i]);
  return out;
}

double paper_entropy(const std::vector<double>& p) {
  double h = 0;
  for (double v : p)
    if (v > 0) h -= v * std::log(v);
  return h;
}

double entropy(const std::vector<double>& p) {
  double total = 0;
  for (double v : p) total += v;
  if (!(total > 0)) return 0;
  double h = 0;
  for (double v : p)
    if (v > 0) {
      const double q = v / total;
      h -= q * std::log(q);
    }
  return h;
}

namespace {

template <class T>
double iou_of(const T* predicted, const T* truth, size_t pixels, double threshold,
              double tolerance) {
  T pmax = 0, tmax = 0;
  for (size_t i = 0; i < pixels; ++i) {
    pmax = std::max(pmax, predicted[i]);
    tmax = std::max(tmax, truth[i]);
  }
  size_t tp = 0, tn = 0;
  for (size_t i = 0; i < pixels; ++i) {
    const double p = pmax > 0 ? predicted[i] / pmax : predicted[i];
    const double t = tmax > 0 ? truth[i] / tmax : truth[i];
    const bool match = std::abs(p - t) <= tolerance;
    if (p > threshold)
      tp += match;
    else
      tn += match;
  }
  const size_t rest = pixels - tn;
  return rest == 0 ? 1.0 : static_cast<double>(tp) / static_cast<double>(rest);
}

}  // namespace

double occupancy_iou(const float* predicted, const float* truth, size_t pixels, double threshold,
                     double tolerance) {
  return iou_of(predicted, truth, pixels, threshold, tolerance);
}

double occupancy_iou(const double* predicted, const double* truth, size_t pixels, double threshold,
                     double tolerance) {
  return iou_of(predicted, truth, pixels, threshold, tolerance);
}

}  // namespace laxray
