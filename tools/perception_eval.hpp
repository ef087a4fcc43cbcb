#pragma once
// Evaluation of the learned perception against the oracle (paper §VI-A): the IoU of the
// network's maps against the dataset's oracle distributions, per split and aspect ratio.
#include <cstddef>
#include <string>
#include <vector>

#include "laxray/io/json_util.hpp"
#include "laxray/perception/distribution.hpp"

namespace laxray {

// occupancy_iou, the paper's metric: perception/distribution.hpp

struct PerceptionEvalOptions {
  std::string data;                       // a `laxray dataset` folder
  std::string model = "models/fcn.onnx";  // its card beside it
  std::vector<std::string> splits = {"val", "test"};
  long limit = 0;   // tuples per split, 0 = all
  int threads = 0;  // 0 = OpenMP default
};

// results/perception.json's content: per split the mean IoU over (tuple, aspect ratio), per
// aspect ratio, for the tuple's own target's ratio, and split by whether the target is seen.
// Predicted tuples (kind "predicted") are left out of those figures and summarised under
// "predicted": IoU where the oracle has mass and the agreement on all-zero labels.
// Throws laxray::Error naming the file for a missing or inconsistent dataset or model.
Json evaluate_perception(const PerceptionEvalOptions& options);

}  // namespace laxray
