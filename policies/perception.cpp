#include "policies/perception.hpp"

namespace laxray {

Occupancy OraclePerception::predict(const Observation& obs) {
  if (!cache_ || !cache_->matches(obs))
    cache_ = std::make_shared<const SilhouetteCache>(obs.camera, obs.shelf, obs.target, grid_);
  return compute_occupancy(obs, *cache_, options_);
}

}  // namespace laxray
