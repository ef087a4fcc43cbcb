#include "policies/perception.hpp"

#include <algorithm>

#include "policies/pose_fit.hpp"

namespace laxray {

Occupancy OraclePerception::predict(const Observation& obs, PredictMode mode) {
  if (!cache_ || !cache_->matches(obs))
    cache_ = std::make_shared<const SilhouetteCache>(obs.camera, obs.shelf, obs.target, grid_);
  Occupancy occ = compute_occupancy(obs, *cache_, options_);
  if (mode == PredictMode::kObserved) observed_violations_ = 0;
  if (occ.consistent_poses > 0) return occ;
  // no exact fit: the poses with the fewest violating pixels
  const std::vector<int> bad = pose_violations(obs, *cache_, options_);
  const int fewest = *std::min_element(bad.begin(), bad.end());
  if (mode == PredictMode::kObserved) observed_violations_ = fewest;
  if (mode == PredictMode::kHypothetical && fewest > observed_violations_) {
    // nothing explains the predicted image as well as reality was explained: no mass anywhere
    std::fill(occ.p2d.begin(), occ.p2d.end(), 0.0);
    std::fill(occ.p1d.begin(), occ.p1d.end(), 0.0);
    occ.entropy = 0;
    return occ;
  }
  std::vector<uint8_t> best(bad.size(), 0);
  for (size_t i = 0; i < bad.size(); ++i) best[i] = bad[i] == fewest;
  Occupancy fit = occupancy_from_poses(*cache_, std::move(best));
  fit.consistent_poses = 0;  // says that this is the best explanation, not an exact one
  return fit;
}

}  // namespace laxray
