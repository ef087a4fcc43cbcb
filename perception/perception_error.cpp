// Controlled perception errors (perception_error.hpp).
#include "laxray/perception/perception_error.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/base/hash.hpp"
#include "laxray/base/rng.hpp"
#include "laxray/perception/distribution.hpp"

namespace laxray {

const OptionTable<PerceptionErrorOptions>& perception_error_option_table() {
  using E = PerceptionErrorOptions;
  static const OptionTable<E> table = [] {
    OptionTable<E> t;
    t.choice("kind", &E::kind,
             {{"none", E::Kind::kNone},
              {"blur", E::Kind::kBlur},
              {"missed", E::Kind::kMissed},
              {"spurious", E::Kind::kSpurious}},
             "how P_t is degraded (perception/perception_error.hpp): none, blur across columns, "
             "missed mass, spurious mass where nothing can hide")
        .real("strength", &E::strength, at_least(0),
              "blur: sigma (pixels); missed: probability a band loses its mass; spurious: share "
              "of the mass moved (both in [0, 1])")
        .integer("band", &E::band, closed(1, 256),
                 "pixels: missed's band of columns, spurious's square")
        .flag("persistent", &E::persistent,
              "one error pattern for the whole rollout instead of one per observation")
        .seed("seed", &E::seed, "base seed of the error draws (keyed by the rollout)");
    return t;
  }();
  return table;
}

void validate_perception_error(const PerceptionErrorOptions& o, const std::string& source) {
  perception_error_option_table().validate(o, source);
  using K = PerceptionErrorOptions::Kind;
  if ((o.kind == K::kMissed || o.kind == K::kSpurious) && o.strength > 1) {
    std::ostringstream got;
    got << o.strength;
    throw Error(source + ".strength must be in [0, 1] for kind " +
                (o.kind == K::kMissed ? "missed" : "spurious") + " (got " + got.str() + ")");
  }
}

namespace {

// FNV-1a over the images a perception reads (depth bits, labels, target mask): the same
// observation gives the same errors. Its start value is its own (not FNV's offset), kept so that
// the committed sweep replays.
uint64_t images_key(const Observation& obs) {
  uint64_t h = fnv1a(obs.depth.data(), obs.depth.size() * sizeof(float), 1469598103934665603ull);
  h = fnv1a(obs.labels.data(), obs.labels.size(), h);
  return fnv1a(obs.target_mask.data(), obs.target_mask.size(), h);
}

// each row convolved with a normalised Gaussian (sigma pixels, cut at 3 sigma; the kernel is
// renormalised where it leaves the image, so no mass is lost at the borders)
void blur_rows(std::vector<double>& p, int W, int H, double sigma) {
  if (!(sigma > 0)) return;
  const int r = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
  std::vector<double> k(static_cast<size_t>(2 * r + 1));
  for (int d = -r; d <= r; ++d)
    k[static_cast<size_t>(d + r)] = std::exp(-0.5 * d * d / (sigma * sigma));
  std::vector<double> out(p.size(), 0.0);
  for (int v = 0; v < H; ++v) {
    const double* row = p.data() + static_cast<size_t>(v) * W;
    double* dst = out.data() + static_cast<size_t>(v) * W;
    for (int u = 0; u < W; ++u) {
      const double m = row[u];
      if (m == 0) continue;
      const int lo = std::max(0, u - r), hi = std::min(W - 1, u + r);
      double norm = 0;
      for (int x = lo; x <= hi; ++x) norm += k[static_cast<size_t>(x - u + r)];
      for (int x = lo; x <= hi; ++x) dst[x] += m * k[static_cast<size_t>(x - u + r)] / norm;
    }
  }
  p.swap(out);
}

// bands of `band` columns lose their mass with probability q; at least the heaviest keeps it
void miss_bands(std::vector<double>& p, int W, int H, int band, double q, Rng& rng) {
  const int bands = (W + band - 1) / band;
  std::vector<double> mass(static_cast<size_t>(bands), 0.0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      mass[static_cast<size_t>(u / band)] += p[static_cast<size_t>(v) * W + u];
  std::vector<char> lose(static_cast<size_t>(bands), 0);
  bool any_kept = false;
  int heaviest = 0;
  for (int b = 0; b < bands; ++b) {
    // one draw per band whatever its mass, so a persistent pattern is the same bands every step
    lose[static_cast<size_t>(b)] = rng.uniform() < q;
    if (mass[static_cast<size_t>(b)] > mass[static_cast<size_t>(heaviest)]) heaviest = b;
    any_kept = any_kept || (!lose[static_cast<size_t>(b)] && mass[static_cast<size_t>(b)] > 0);
  }
  if (!any_kept) lose[static_cast<size_t>(heaviest)] = 0;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if (lose[static_cast<size_t>(u / band)]) p[static_cast<size_t>(v) * W + u] = 0;
}

// a share q of the mass onto squares where the image shows the empty shelf to its back
void add_spurious(std::vector<double>& p, const Observation& obs, const std::vector<float>& empty,
                  int band, double q, Rng& rng) {
  const int W = obs.width(), H = obs.height();
  const int squares = std::max(1, (W / 64) * (H / 64));
  std::vector<char> chosen(p.size(), 0);
  size_t count = 0;
  for (int s = 0; s < squares; ++s) {
    const int u0 = static_cast<int>(rng.uniform_int(0, std::max(0, W - band)));
    const int v0 = static_cast<int>(rng.uniform_int(0, std::max(0, H - band)));
    for (int v = v0; v < std::min(H, v0 + band); ++v)
      for (int u = u0; u < std::min(W, u0 + band); ++u) {
        const size_t i = static_cast<size_t>(v) * W + u;
        // nothing can hide here: the ray meets the empty shelf's own surface (nothing in front)
        const bool open = empty[i] > 0 && obs.depth[i] > 0 && obs.depth[i] >= empty[i] - 0.005f &&
                          obs.labels[i] == kNoObject && obs.target_mask[i] == 0;
        if (open && !chosen[i]) {
          chosen[i] = 1;
          ++count;
        }
      }
  }
  if (count == 0 || !(q > 0)) return;
  for (double& m : p) m *= 1 - q;
  const double each = q / static_cast<double>(count);
  for (size_t i = 0; i < p.size(); ++i)
    if (chosen[i]) p[i] += each;
}

}  // namespace

void degrade_occupancy(Occupancy& occ, const Observation& obs, const PerceptionErrorOptions& o,
                       uint64_t key, const std::vector<float>* empty_depth) {
  using K = PerceptionErrorOptions::Kind;
  if (!o.enabled() || occ.p2d.empty()) return;
  const int W = occ.width, H = occ.height;
  if (occ.p2d.size() != static_cast<size_t>(W) * H)
    throw Error("perception_error: the distribution's image is not width x height");
  std::vector<double>& p = occ.p2d;
  double total = 0;
  for (double m : p) total += m;
  if (!(total > 0)) return;  // an all-zero prediction stays zero
  Rng rng(key);
  if (o.kind == K::kBlur) blur_rows(p, W, H, o.strength);
  if (o.kind == K::kMissed) miss_bands(p, W, H, o.band, o.strength, rng);
  if (o.kind == K::kSpurious) {
    const std::vector<float> own =
        empty_depth ? std::vector<float>{} : empty_shelf_depth(obs.camera, obs.shelf);
    add_spurious(p, obs, empty_depth ? *empty_depth : own, o.band, o.strength, rng);
  }
  // renormalised to the mass it had (1 for a real observation)
  double now = 0;
  for (double m : p) now += m;
  for (double& m : p) m *= total / now;
  occ.p1d = collapse_columns(p, W, H);
  occ.entropy = entropy(occ.p1d);
  occ.consistent.clear();
  occ.exact.clear();
  occ.violations.clear();
  occ.exact_coverage = {};
  occ.consistent_poses = 0;
}

PerceptionWithErrors::PerceptionWithErrors(Perception& inner, const PerceptionErrorOptions& options,
                                           uint64_t rollout_key)
    : inner_(inner), options_(options), rollout_key_(rollout_key) {
  validate_perception_error(options, "perception_error");
}

Occupancy PerceptionWithErrors::predict(const Observation& obs, PredictMode mode) {
  Occupancy occ = inner_.predict(obs, mode);
  const uint64_t key = options_.persistent
                           ? stream_key(options_.seed, {rollout_key_})
                           : stream_key(options_.seed, {rollout_key_, images_key(obs)});
  if (mode == PredictMode::kObserved && !occ.p2d.empty()) {
    const std::vector<double> clean = occ.p2d;
    degrade_occupancy(occ, obs, options_, key, &empty_depth_.of(obs));
    iou_sum_ += occupancy_iou(occ.p2d.data(), clean.data(), clean.size());
    ++observed_;
  } else {
    degrade_occupancy(occ, obs, options_, key, &empty_depth_.of(obs));
  }
  return occ;
}

Occupancy PerceptionWithErrors::predict_update(const Observation& obs, const Observation& parent,
                                               const Occupancy& parent_occ,
                                               const PixelRect& changed, PredictMode mode) {
  // the errors need the image of P_t, which an incremental update does not make
  (void)parent;
  (void)parent_occ;
  (void)changed;
  return predict(obs, mode);
}

}  // namespace laxray
