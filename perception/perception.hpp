#pragma once
// Perception: an occupancy distribution from an observation. Policies hold a Perception and
// never know which implementation it is: the exact oracle here, the learned FCN in
// fcn_perception.hpp.
#include <memory>
#include <vector>

#include "laxray/perception/occupancy.hpp"

namespace laxray {

// kObserved: a real observation; the distribution always has mass (if no pose fits exactly,
// the best-explaining ones are used). kHypothetical: a policy's predicted observation (DER-n):
// poses that explain it as well as the last real observation was explained (exactly, or with
// as few violating pixels) keep their mass; when none does, the prediction is that the target
// would have been seen wherever it could have been, and the distribution is all zero.
enum class PredictMode { kObserved, kHypothetical };

class Perception {
 public:
  virtual ~Perception() = default;
  virtual const char* name() const = 0;
  virtual Occupancy predict(const Observation& obs, PredictMode mode = PredictMode::kObserved) = 0;
  // The distribution of `obs`, which equals `parent` outside the pixel rectangle `changed`,
  // where `parent_occ` is this perception's result for `parent` (DER-n's predicted
  // observations). By default predict(obs, mode). The oracle re-tests only the poses whose
  // silhouettes meet `changed` (the same poses as predict) and leaves p2d empty.
  virtual Occupancy predict_update(const Observation& obs, const Observation& parent,
                                   const Occupancy& parent_occ, const PixelRect& changed,
                                   PredictMode mode) {
    (void)parent;
    (void)parent_occ;
    (void)changed;
    return predict(obs, mode);
  }
  // The distributions of several observations, in order: the same results as predict on each
  // (which the default calls). A perception for which one call on many observations costs less
  // than many calls (the FCN: one network pass over a batch) overrides it and says so in
  // batches(); DER-n then predicts a node's children together.
  virtual std::vector<Occupancy> predict_batch(const std::vector<const Observation*>& obs,
                                               PredictMode mode) {
    std::vector<Occupancy> out;
    out.reserve(obs.size());
    for (const Observation* o : obs) out.push_back(predict(*o, mode));
    return out;
  }
  virtual bool batches() const { return false; }
  // The silhouettes of the pose grid behind `Occupancy::consistent` (the poses the last
  // predict described), when this perception reasons over target poses; null otherwise (the
  // FCN's distribution has no poses). Shared, read-only.
  virtual std::shared_ptr<const SilhouetteCache> silhouettes() const { return nullptr; }
};

// The exact geometric oracle. The silhouette cache depends only on camera, shelf and target:
// pass one in to share it (read-only) between rollouts and threads; otherwise it is built on
// first use and rebuilt when an observation's set-up differs.
class OraclePerception : public Perception {
 public:
  explicit OraclePerception(PoseGrid grid = {}, OccupancyOptions options = {},
                            std::shared_ptr<const SilhouetteCache> cache = nullptr)
      : grid_(grid), options_(options), cache_(std::move(cache)) {}
  const char* name() const override { return "oracle"; }
  Occupancy predict(const Observation& obs, PredictMode mode = PredictMode::kObserved) override;
  Occupancy predict_update(const Observation& obs, const Observation& parent,
                           const Occupancy& parent_occ, const PixelRect& changed,
                           PredictMode mode) override;
  std::shared_ptr<const SilhouetteCache> silhouettes() const override { return cache_; }

 private:
  // the distribution from the exact test's flags, with the fallbacks described above
  // (`parent`, `parent_occ` and `changed`, when given, let the violation counts be updated
  // instead of recounted)
  Occupancy from_flags(const Observation& obs, std::vector<uint8_t> exact, PredictMode mode,
                       bool with_image, const Observation* parent = nullptr,
                       const Occupancy* parent_occ = nullptr, const PixelRect* changed = nullptr);

  PoseGrid grid_;
  OccupancyOptions options_;
  std::shared_ptr<const SilhouetteCache> cache_;
  int observed_violations_ = 0;  // fewest violating pixels of the last real observation
};

}  // namespace laxray
