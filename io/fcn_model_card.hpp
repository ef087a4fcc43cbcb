#pragma once
// The FCN's model card (JSON, the .json beside the .onnx) read into perception's plain
// FcnModelCard, and a model loaded from its path: JSON is io's, so the perception layer stays
// free of it (docs/architecture.md). Installed: how an outside project loads the FCN.
#include <memory>
#include <string>

#include "laxray/perception/fcn_perception.hpp"

namespace laxray {

// The card at `card_path`: input.shape = [1, 2, H, W] with 8 <= H, W <= 4096,
// output.aspect_ratios, and hypothetical.zero_below and floor numbers if present. Throws
// laxray::Error naming the file when it cannot be opened or is not such a card; the values'
// ranges are FcnModel's to check.
FcnModelCard read_fcn_model_card(const std::string& card_path);

// The model at `onnx_path` with the card beside it (fcn_card_path): models/fcn.onnx and
// models/fcn.json. Throws laxray::Error naming the file at fault (FcnModel's errors).
std::shared_ptr<const FcnModel> load_fcn_model(const std::string& onnx_path);

}  // namespace laxray
