#pragma once
// The learned perception (paper §IV-A): the FCN trained by scripts/train_fcn.py, exported to
// ONNX and run with OpenCV DNN. Input and output follow perception/net_input.hpp: the observation
// reduced to the network's size (nearest depth, target mask), one output map per target aspect
// ratio; the channel of the ratio closest to the observed target's (in log ratio) is expanded
// back to the camera's image and normalised into the distribution.
#include <memory>
#include <string>
#include <vector>

#include "laxray/perception/perception.hpp"

namespace laxray {

// OpenCV's version as its library reports it (the FCN's runtime), e.g. "4.6.0"
std::string opencv_version();

// Off (the default): every FcnModel made afterwards runs OpenCV at its baseline kernels
// (cv::setUseOptimized(false), process-wide), so the FCN gives the same outputs on every x86-64
// machine. On: OpenCV dispatches to the CPU's best kernels (AVX2, AVX-512), faster
// (results/bench_fcn.md) but machine-dependent in the last bits, and so in decisions. Until
// set, the environment decides: LAXRAY_FCN_CPU_DISPATCH=1 on, unset or 0 off (anything else:
// laxray::Error naming the variable).
void set_fcn_cpu_dispatch(bool on);
bool fcn_cpu_dispatch();

// A model card's contents (the .json beside the .onnx: input.shape = [1, 2, H, W],
// output.aspect_ratios, hypothetical.zero_below, floor), as plain values: the card is read by
// io/fcn_model_card.hpp (load_fcn_model), perception parses no JSON (docs/architecture.md).
struct FcnModelCard {
  std::string path;  // the card's file: errors about its values name it
  int width = 0, height = 0;
  std::vector<double> aspect_ratios;  // one per output channel
  double zero_below = 0;              // hypothetical.zero_below (0 when absent)
  double floor = 0;                   // floor (0 when absent)
};

// the card beside a model: models/fcn.onnx -> models/fcn.json
std::string fcn_card_path(const std::string& onnx_path);

// A loaded model: the ONNX bytes and the shapes from its model card. Checked on load by running
// it once. Throws laxray::Error naming the file when a card value is out of range, the model is
// missing, unreadable or corrupt, or the network does not map a 1x2xHxW input to a 1xKxHxW output
// with K = the card's aspect ratios. Immutable: share one between threads. From a path (the card
// read beside it): load_fcn_model in io/fcn_model_card.hpp.
class FcnModel {
 public:
  FcnModel(const std::string& onnx_path, const FcnModelCard& card);
  ~FcnModel();
  const std::string& path() const { return path_; }
  int width() const { return width_; }
  int height() const { return height_; }
  const std::vector<double>& aspect_ratios() const { return ratios_; }
  // the output channel used for a target of this height : width ratio
  int channel_for(double aspect_ratio) const;
  // card key hypothetical.zero_below (0 when absent): on a predicted image, an output channel
  // whose maximum stays below this says "the target would have been seen" (no mass)
  double hypothetical_zero_below() const { return zero_below_; }
  // card key floor (0 when absent): output below this fraction of the channel's maximum is
  // taken as zero before normalising (the IoU metric's "positive" threshold is 0.1)
  double floor() const { return floor_; }
  // (K x H x W) network output for a (2 x H x W) input; each thread runs its own copy of the
  // network (OpenCV nets are not re-entrant), built on the thread's first call
  std::vector<float> run(const std::vector<float>& input) const;
  // (n x K x H x W) outputs for n inputs (n x 2 x H x W) in one forward pass (OpenCV DNN takes
  // a batch); n >= 1
  std::vector<float> run_batch(const std::vector<float>& inputs, int n) const;

 private:
  std::string path_;
  std::vector<unsigned char> onnx_;
  int width_ = 0, height_ = 0;
  std::vector<double> ratios_;
  double zero_below_ = 0;
  double floor_ = 0;
  unsigned long serial_ = 0;  // identifies this model in the per-thread network cache
};

class FcnPerception : public Perception {
 public:
  explicit FcnPerception(std::shared_ptr<const FcnModel> model) : model_(std::move(model)) {}
  const char* name() const override { return "fcn"; }
  const FcnModel& model() const { return *model_; }
  // the network only sees images; reports total_poses = consistent_poses = 0 (no pose grid).
  // An all-zero output gives zero mass; so does, for kHypothetical (DER-n's predicted images),
  // a channel whose maximum is below the card's hypothetical.zero_below: the networks trained
  // on predicted tuples (tools/dataset.hpp) learn the oracle's "nowhere left to hide"
  // (their raw outputs are maps scaled to a maximum of 1, or all zero).
  Occupancy predict(const Observation& obs, PredictMode mode = PredictMode::kObserved) override;
  // one network pass per kMaxBatch observations; the outputs equal predict's, image by image
  // (bench/perf/bench_fcn.cpp's BM_FcnForwardBatch measures both and their difference)
  std::vector<Occupancy> predict_batch(const std::vector<const Observation*>& obs,
                                       PredictMode mode) override;
  bool batches() const override { return true; }
  static constexpr int kMaxBatch = 32;

 private:
  // the distribution from the network's (K x H x W) output for `obs`
  Occupancy from_output(const Observation& obs, const float* out, PredictMode mode) const;
  std::shared_ptr<const FcnModel> model_;
};

}  // namespace laxray
