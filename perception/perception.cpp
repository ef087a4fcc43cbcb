#include "laxray/perception/perception.hpp"

#include <algorithm>

#include "laxray/perception/consistency_detail.hpp"
#include "laxray/perception/consistency_update.hpp"
#include "laxray/perception/pose_fit.hpp"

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
                                       PredictMode mode, bool with_image, const Observation* parent,
                                       const Occupancy* parent_occ, const PixelRect* changed) {
  // (best-explaining poses: never an empty set)
  auto distribution = [&](std::vector<uint8_t> flags) {
    if (with_image) return occupancy_from_poses(*cache_, std::move(flags));
    const ColumnCoverage coverage = column_coverage(*cache_, flags);
    return occupancy_columns_from_poses(*cache_, std::move(flags), coverage);
  };
  Occupancy occ;
  if (with_image) {
    occ = occupancy_from_poses(*cache_, exact);
    occ.exact_coverage = column_coverage(*cache_, exact);  // what predictions from it update
  } else {
    // the lookahead: the parent's column coverage, updated by the poses whose flag changed
    ColumnCoverage coverage =
        parent_occ && !parent_occ->exact_coverage.count.empty()
            ? column_coverage_update(*cache_, parent_occ->exact_coverage, parent_occ->exact, exact)
            : column_coverage(*cache_, exact);
    occ = occupancy_columns_from_poses(*cache_, exact, coverage);
    occ.exact_coverage = std::move(coverage);
  }
  occ.exact = std::move(exact);
  if (mode == PredictMode::kObserved) observed_violations_ = 0;
  const bool hypothetical = mode == PredictMode::kHypothetical;
  // while reality had no exact fit, a lookahead chain keeps its violation counts up to date
  // (only the poses a push affects are recounted), exact fit or not
  if (hypothetical && observed_violations_ > 0 && parent && parent_occ &&
      parent_occ->violations_cap == observed_violations_) {
    occ.violations = pose_violations_capped_update(obs, *cache_, options_, observed_violations_,
                                                   *parent, parent_occ->violations, *changed);
    occ.violations_cap = observed_violations_;
  }
  if (occ.consistent_poses > 0) return occ;
  // nothing explains a predicted image as well as reality was explained: no mass anywhere
  auto no_mass = [&] {
    std::fill(occ.p2d.begin(), occ.p2d.end(), 0.0);
    std::fill(occ.p1d.begin(), occ.p1d.end(), 0.0);
    occ.entropy = 0;
  };
  // no exact fit: the poses with the fewest violating pixels. A predicted observation only
  // needs the poses that explain it as well as reality was: counts beyond that are capped
  // (the same decision, much less work; none at all when reality fitted exactly)
  if (hypothetical && observed_violations_ == 0) {
    no_mass();
    return occ;
  }
  std::vector<int> bad;
  if (!occ.violations.empty())
    bad = std::move(occ.violations);
  else if (hypothetical)
    bad = pose_violations_capped(obs, *cache_, options_, observed_violations_);
  else
    bad = pose_violations_to_minimum(obs, *cache_, options_);
  const int fewest = *std::min_element(bad.begin(), bad.end());
  if (mode == PredictMode::kObserved) observed_violations_ = fewest;
  // kept capped, so that predictions from this observation can update them
  for (int& b : bad) b = std::min(b, observed_violations_ + 1);
  occ.violations_cap = observed_violations_;
  if (hypothetical && fewest > observed_violations_) {
    no_mass();
    occ.violations = std::move(bad);
    return occ;
  }
  std::vector<uint8_t> best(bad.size(), 0);
  for (size_t i = 0; i < bad.size(); ++i) best[i] = bad[i] == fewest;
  Occupancy fit = distribution(std::move(best));
  fit.exact = std::move(occ.exact);
  fit.exact_coverage = std::move(occ.exact_coverage);
  fit.violations = std::move(bad);
  fit.violations_cap = observed_violations_;
  fit.consistent_poses = 0;  // says that this is the best explanation, not an exact one
  return fit;
}

}  // namespace laxray
