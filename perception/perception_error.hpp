#pragma once
// Controlled perception errors (beyond the paper): any perception's distribution
// degraded in one named way, so that what an imperfect P_t does to each policy can be measured
// at a known quality. The paper's FCN scored IoU 0.79 (validation) and 0.53 (unseen objects)
// against its ground truth; the oracle is exact, and our FCN nearly so on Table I's shapes.
//
// The kinds, each on P_t's image p2d (then P(x) and its entropy follow, as for every perception):
//   - blur: each image row convolved with a Gaussian of `strength` pixels along x (mass spills
//     across columns, into places the image rules out);
//   - missed: the image cut into bands of `band` columns; each band loses its mass with
//     probability `strength` (the target's possible places missed; when every band would lose
//     it, the band with the most mass keeps it);
//   - spurious: a share `strength` of the mass moved, equally, onto the pixels of randomly placed
//     squares of `band` pixels (one per 64 x 64 pixels of image) where the image shows that
//     nothing can hide: the empty shelf seen to its back (the depth there is the empty shelf's,
//     less 5 mm).
// An all-zero distribution (a prediction where the target would have been seen) stays zero.
// The random draws are keyed by (seed, the rollout's key, the observation's images) with
// `persistent` false: errors drawn anew for every observation; with `persistent` true by (seed,
// the rollout's key) only: one error pattern (the same bands, the same squares, in image
// coordinates) for the whole rollout, errors that a history cannot average out.
//
// A degraded distribution has no pose set: `consistent` is left empty and silhouettes() is
// null, as for the FCN, so unveil and belief weigh poses by P_t like they do with the FCN.
#include <cstdint>
#include <memory>
#include <vector>

#include "laxray/base/empty_depth_cache.hpp"
#include "laxray/base/options.hpp"
#include "laxray/perception/perception.hpp"

namespace laxray {

struct PerceptionErrorOptions {
  enum class Kind { kNone, kBlur, kMissed, kSpurious };
  Kind kind = Kind::kNone;
  // blur: sigma in pixels; missed: the probability a band loses its mass; spurious: the share
  // of the mass moved
  double strength = 0;
  int band = 8;             // pixels: missed's band width, spurious's square side
  bool persistent = false;  // one error pattern per rollout instead of one per observation
  uint64_t seed = 0;        // base seed of the draws
  bool enabled() const { return kind != Kind::kNone; }
};

// its keys (the bench's "perception_error" section, docs/options.md)
const OptionTable<PerceptionErrorOptions>& perception_error_option_table();
// the table's ranges (missed and spurious: strength in [0, 1]); errors name `source`
void validate_perception_error(const PerceptionErrorOptions& options, const std::string& source);

// `occ` (of `obs`) degraded in place: p2d, p1d and entropy replaced, the pose flags dropped.
// `key` keys the draws (the caller's: see above). No-op for kind none or an empty p2d.
// `empty_depth`: empty_shelf_depth of obs's set-up, which spurious reads (null: computed here).
void degrade_occupancy(Occupancy& occ, const Observation& obs,
                       const PerceptionErrorOptions& options, uint64_t key,
                       const std::vector<float>* empty_depth = nullptr);

// A perception with errors: `inner`'s distribution degraded (every call, predictions
// included: DER-n's predicted images meet the same imperfect perception). It records the
// paper's IoU (occupancy_iou, distribution.hpp) of each real observation's degraded p2d
// against `inner`'s, the quality level a sweep reports.
class PerceptionWithErrors : public Perception {
 public:
  PerceptionWithErrors(Perception& inner, const PerceptionErrorOptions& options,
                       uint64_t rollout_key);
  const char* name() const override { return inner_.name(); }
  Occupancy predict(const Observation& obs, PredictMode mode = PredictMode::kObserved) override;
  Occupancy predict_update(const Observation& obs, const Observation& parent,
                           const Occupancy& parent_occ, const PixelRect& changed,
                           PredictMode mode) override;
  std::shared_ptr<const SilhouetteCache> silhouettes() const override { return nullptr; }

  // mean IoU over the real observations so far (-1 when none), and their count
  double iou_mean() const { return observed_ > 0 ? iou_sum_ / observed_ : -1.0; }
  int observed() const { return observed_; }

 private:
  Perception& inner_;
  PerceptionErrorOptions options_;
  uint64_t rollout_key_;
  EmptyDepthCache empty_depth_;  // spurious errors read it at every call
  double iou_sum_ = 0;
  int observed_ = 0;
};

}  // namespace laxray
