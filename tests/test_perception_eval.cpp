// The paper's IoU on hand-made maps.
#include <catch2/catch.hpp>

#include "engine/perception_eval.hpp"

using namespace laxray;

TEST_CASE("occupancy IoU on hand-made maps", "[perception_eval]") {
  // identical maps (any scale): every pixel matches -> IoU 1
  const std::vector<float> gt = {0, 0, 1, 0.5f, 0, 0};
  const std::vector<float> twice = {0, 0, 2, 1, 0, 0};
  CHECK(occupancy_iou(twice.data(), gt.data(), gt.size()) == Approx(1.0));

  // predicted mass where there is none: 2 true positives, 1 false positive, 3 true negatives
  // -> TP / (6 - TN) = 2 / 3
  const std::vector<float> extra = {0, 0, 1, 0.5f, 1, 0};
  CHECK(occupancy_iou(extra.data(), gt.data(), gt.size()) == Approx(2.0 / 3.0));

  // a positive off by more than 0.2 is no true positive: 0.5 vs 0.8 of max
  const std::vector<float> off = {0, 0, 1, 0.8f, 0, 0};
  CHECK(occupancy_iou(off.data(), gt.data(), gt.size()) == Approx(1.0 / 2.0));

  // a missed pixel below the threshold but within 0.2 is a true negative (the paper's rule):
  // gt 0.15 vs predicted 0 -> not in the union
  const std::vector<float> faint = {0, 0, 1, 0.15f, 0, 0};
  const std::vector<float> peak_only = {0, 0, 1, 0, 0, 0};
  CHECK(occupancy_iou(peak_only.data(), faint.data(), faint.size()) == Approx(1.0));
  // ... and beyond 0.2 it is a false negative: 1 TP / (6 - 4 TN)
  CHECK(occupancy_iou(peak_only.data(), gt.data(), gt.size()) == Approx(1.0 / 2.0));

  // all-zero prediction and truth: every pixel a true negative
  const std::vector<float> zero(6, 0.0f);
  CHECK(occupancy_iou(zero.data(), zero.data(), zero.size()) == Approx(1.0));
  // all-zero prediction against a real map: no positives, 0
  CHECK(occupancy_iou(zero.data(), gt.data(), gt.size()) == Approx(0.0));
}
