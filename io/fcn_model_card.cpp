#include "laxray/io/fcn_model_card.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/perception/net_input.hpp"

namespace laxray {

FcnModelCard read_fcn_model_card(const std::string& card_path) {
  std::ifstream card_in(card_path);
  if (!card_in)
    throw Error(card_path + ": cannot open the model card (the .json beside the model)");
  FcnModelCard card;
  card.path = card_path;
  // any missing key, wrong type or shape out of bounds is the one "not a model card" error
  // (the messages of docs/bad-input.md); the values' ranges are FcnModel's to check
  try {
    nlohmann::json j;
    card_in >> j;
    const auto shape = j.at("input").at("shape").get<std::vector<int>>();
    if (shape.size() != 4 || shape[0] != 1 || shape[1] != kNetInputChannels || shape[2] < 8 ||
        shape[3] < 8 || shape[2] > 4096 || shape[3] > 4096)
      throw Error("");
    card.height = shape[2];
    card.width = shape[3];
    card.aspect_ratios = j.at("output").at("aspect_ratios").get<std::vector<double>>();
    if (j.contains("hypothetical"))
      card.zero_below = j["hypothetical"].at("zero_below").get<double>();
    if (j.contains("floor")) card.floor = j["floor"].get<double>();
  } catch (const std::exception&) {
    throw Error(
        card_path +
        ": not a model card (needs input.shape = [1, 2, H, W] with 8 <= H, W <= "
        "4096 and output.aspect_ratios; hypothetical.zero_below and floor numbers if present)");
  }
  return card;
}

std::shared_ptr<const FcnModel> load_fcn_model(const std::string& onnx_path) {
  // a bad LAXRAY_FCN_CPU_DISPATCH is reported before anything about the files, as when the
  // model read its own card
  (void)fcn_cpu_dispatch();
  return std::make_shared<const FcnModel>(onnx_path, read_fcn_model_card(fcn_card_path(onnx_path)));
}

}  // namespace laxray
