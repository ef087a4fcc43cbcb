#include "policies/perception.hpp"

#include <algorithm>

#include "policies/pose_fit.hpp"

namespace laxray {

Occupancy OraclePerception::predict(const Observation& obs, PredictMode mode) {
  if (!cache_ || !cache_->matches(obs))
    cache_ = std::make_shared<const SilhouetteCache>(obs.camera, obs.shelf, obs.target, grid_);
  return from_flags(obs, validated_consistent_poses(obs, *cache_, options_), mode, true);
}

Occupancy OraclePerception::predict_update(const Observation& obs, const Observation& parent,
                                           const Occupancy& parent_occ, const PixelRect& changed,
                                           PredictMode mode) {
  if (!cache_ || !cache_->matches(obs) || parent_occ.exact.empty()) return predict(obs, mode);
  return from_flags(
      obs, consistent_poses_update(obs, *cache_, options_, parent, parent_occ.exact, changed), mode,
      false);
}

Occupancy OraclePerception::from_flags(const Observation& obs, std::vector<uint8_t> exact,
                                       PredictMode mode, bool with_image) {
  auto distribution = [&](std::vector<uint8_t> flags) {
    return with_image ? occupancy_from_poses(*cache_, std::move(flags))
                      : occupancy_columns_from_poses(*cache_, std::move(flags));
  };
  Occupancy occ = distribution(exact);
  occ.exact = std::move(exact);
  if (mode == PredictMode::kObserved) observed_violations_ = 0;
  if (occ.consistent_poses > 0) return occ;
  // nothing explains a predicted image as well as reality was explained: no mass anywhere
  auto no_mass = [&] {
    std::fill(occ.p2d.begin(), occ.p2d.end(), 0.0);
    std::fill(occ.p1d.begin(), occ.p1d.end(), 0.0);
    occ.entropy = 0;
    return occ;
  };
  // no exact fit: the poses with the fewest violating pixels. A predicted observation only
  // needs the poses that explain it as well as reality was: counts beyond that are capped
  // (the same decision, much less work; none at all when reality fitted exactly)
  const bool hypothetical = mode == PredictMode::kHypothetical;
  if (hypothetical && observed_violations_ == 0) return no_mass();
  const std::vector<int> bad =
      hypothetical ? pose_violations_capped(obs, *cache_, options_, observed_violations_)
                   : pose_violations(obs, *cache_, options_);
  const int fewest = *std::min_element(bad.begin(), bad.end());
  if (mode == PredictMode::kObserved) observed_violations_ = fewest;
  if (hypothetical && fewest > observed_violations_) return no_mass();
  std::vector<uint8_t> best(bad.size(), 0);
  for (size_t i = 0; i < bad.size(); ++i) best[i] = bad[i] == fewest;
  Occupancy fit = distribution(std::move(best));
  fit.exact = std::move(occ.exact);
  fit.consistent_poses = 0;  // says that this is the best explanation, not an exact one
  return fit;
}

}  // namespace laxray
