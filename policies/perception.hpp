#pragma once
// Perception: an occupancy distribution from an observation. Policies hold a Perception and
// never know which implementation it is: the exact oracle here, the learned FCN later.
#include <memory>

#include "policies/occupancy.hpp"

namespace laxray {

class Perception {
 public:
  virtual ~Perception() = default;
  virtual const char* name() const = 0;
  virtual Occupancy predict(const Observation& obs) = 0;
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
  Occupancy predict(const Observation& obs) override;

 private:
  PoseGrid grid_;
  OccupancyOptions options_;
  std::shared_ptr<const SilhouetteCache> cache_;
};

}  // namespace laxray
