#include "laxray/perception/fcn_perception.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <opencv2/core.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>

#include "laxray/base/error.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/perception/net_input.hpp"

namespace laxray {

std::string opencv_version() {
  return cv::getVersionString();
}

namespace {
// 1 on, 0 off, -1 not yet read from LAXRAY_FCN_CPU_DISPATCH (unset, "" or "0": off; "1": on)
std::atomic<int> cpu_dispatch{-1};
int cpu_dispatch_from_env() {
  const char* v = std::getenv("LAXRAY_FCN_CPU_DISPATCH");
  const std::string s = v ? v : "";
  if (s.empty() || s == "0") return 0;
  if (s == "1") return 1;
  throw Error("LAXRAY_FCN_CPU_DISPATCH: '" + s + "' is neither 0 nor 1");
}
}  // namespace

void set_fcn_cpu_dispatch(bool on) {
  cpu_dispatch = on ? 1 : 0;
}
bool fcn_cpu_dispatch() {
  int d = cpu_dispatch.load();
  if (d < 0) {
    d = cpu_dispatch_from_env();
    cpu_dispatch = d;
  }
  return d == 1;
}

namespace {

std::atomic<unsigned long> next_serial{1};

// OpenCV's own description of a failure, on one line and short (its what() spans lines)
std::string one_line(const cv::Exception& e) {
  std::string m = e.err.substr(0, 160);
  for (char& c : m)
    if (c == '\n' || c == '\r') c = ' ';
  return m;
}

// one network per thread, rebuilt when the thread switches to another model
struct ThreadNet {
  unsigned long serial = 0;
  cv::dnn::Net net;
};
thread_local ThreadNet thread_net;

cv::dnn::Net build_net(const std::vector<unsigned char>& onnx) {
  cv::dnn::Net net = cv::dnn::readNetFromONNX(onnx);
  net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
  return net;
}

// (n x channels x H x W) outputs for (n x 2 x H x W) inputs, one forward pass
std::vector<float> forward(cv::dnn::Net& net, const float* input, int n, int width, int height,
                           int channels, const std::string& path) {
  const int in_shape[4] = {n, kNetInputChannels, height, width};
  const cv::Mat blob(4, in_shape, CV_32F, const_cast<float*>(input));
  net.setInput(blob);
  const cv::Mat out = net.forward();
  if (out.dims != 4 || out.size[0] != n || out.size[1] != channels || out.size[2] != height ||
      out.size[3] != width || out.type() != CV_32F)
    throw Error(path + ": the network's output is not " + std::to_string(n) + "x" +
                std::to_string(channels) + "x" + std::to_string(height) + "x" +
                std::to_string(width) + " float");
  const cv::Mat flat = out.isContinuous() ? out : out.clone();
  const float* p = flat.ptr<float>();
  return std::vector<float>(p, p + static_cast<size_t>(n) * channels * width * height);
}

}  // namespace

std::string fcn_card_path(const std::string& onnx) {
  const size_t dot = onnx.rfind('.');
  const size_t slash = onnx.rfind('/');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  return (has_ext ? onnx.substr(0, dot) : onnx) + ".json";
}

FcnModel::FcnModel(const std::string& onnx_path, const FcnModelCard& card)
    : path_(onnx_path),
      width_(card.width),
      height_(card.height),
      ratios_(card.aspect_ratios),
      zero_below_(card.zero_below),
      floor_(card.floor) {
  // one OpenCV thread per network: callers parallelise over rollouts (OpenMP) instead; OpenCV
  // logs nothing (its failures are reported once, as our error)
  cv::setNumThreads(1);
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
  // OpenCV's kernels at its baseline (SSE2/SSE3 on x86-64) whatever the CPU has: its AVX2 / AVX-512
  // convolutions sum in another order, so the same model gave other outputs, and other
  // decisions, on another machine (docs/determinism.md; the cost in results/bench_fcn.md)
  cv::setUseOptimized(fcn_cpu_dispatch());
  // the card's values (read by io's read_fcn_model_card, which already refuses a shape out of
  // these bounds with its own message; a card built by hand meets the check here)
  const std::string& card_file = card.path;
  if (width_ < 8 || height_ < 8 || width_ > 4096 || height_ > 4096)
    throw Error(card_file + ": input.shape must be [1, 2, H, W] with 8 <= H, W <= 4096");
  if (!(zero_below_ >= 0 && zero_below_ < 1))
    throw Error(card_file + ": hypothetical.zero_below must be in [0, 1)");
  if (!(floor_ >= 0 && floor_ < 1)) throw Error(card_file + ": floor must be in [0, 1)");
  if (ratios_.empty() || ratios_.size() > 64)
    throw Error(card_file + ": output.aspect_ratios must list 1 to 64 ratios");
  for (double r : ratios_)
    if (!(r > 0) || !std::isfinite(r))
      throw Error(card_file + ": output.aspect_ratios must be positive numbers");

  std::ifstream in(onnx_path, std::ios::binary);
  if (!in) throw Error(onnx_path + ": cannot open the ONNX model");
  onnx_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  if (onnx_.empty()) throw Error(onnx_path + ": the ONNX model file is empty");
  // parse and run once on zeros: corrupt files and wrong shapes fail here, not mid-run
  try {
    cv::dnn::Net net = build_net(onnx_);
    if (net.empty()) throw Error(onnx_path + ": OpenCV read no network from the file");
    const std::vector<float> zeros(static_cast<size_t>(kNetInputChannels) * width_ * height_);
    (void)forward(net, zeros.data(), 1, width_, height_, static_cast<int>(ratios_.size()),
                  onnx_path);
  } catch (const cv::Exception& e) {
    throw Error(onnx_path + ": not a usable ONNX model for a 1x2x" + std::to_string(height_) + "x" +
                std::to_string(width_) + " input (OpenCV: " + one_line(e) + ")");
  }
  serial_ = next_serial.fetch_add(1);
}

FcnModel::~FcnModel() = default;

int FcnModel::channel_for(double aspect_ratio) const {
  int best = 0;
  for (size_t i = 1; i < ratios_.size(); ++i)
    if (std::abs(std::log(ratios_[i] / aspect_ratio)) <
        std::abs(std::log(ratios_[static_cast<size_t>(best)] / aspect_ratio)))
      best = static_cast<int>(i);
  return best;
}

std::vector<float> FcnModel::run(const std::vector<float>& input) const {
  return run_batch(input, 1);
}

std::vector<float> FcnModel::run_batch(const std::vector<float>& inputs, int n) const {
  const size_t one = static_cast<size_t>(kNetInputChannels) * width_ * height_;
  if (n < 1 || inputs.size() != one * static_cast<size_t>(n))
    throw Error(path_ + ": input of the wrong size for the network");
  if (thread_net.serial != serial_) {
    thread_net.net = build_net(onnx_);
    thread_net.serial = serial_;
  }
  try {
    return forward(thread_net.net, inputs.data(), n, width_, height_,
                   static_cast<int>(ratios_.size()), path_);
  } catch (const cv::Exception& e) {
    throw Error(path_ + ": OpenCV failed to run the network (" + one_line(e) + ")");
  }
}

Occupancy FcnPerception::predict(const Observation& obs, PredictMode mode) {
  validate_observation(obs);
  const std::vector<float> out = model_->run(net_input(obs, model_->width(), model_->height()));
  return from_output(obs, out.data(), mode);
}

std::vector<Occupancy> FcnPerception::predict_batch(const std::vector<const Observation*>& obs,
                                                    PredictMode mode) {
  const int nw = model_->width(), nh = model_->height();
  const size_t input = static_cast<size_t>(kNetInputChannels) * nw * nh;
  const size_t output = model_->aspect_ratios().size() * static_cast<size_t>(nw) * nh;
  std::vector<Occupancy> result;
  result.reserve(obs.size());
  std::vector<float> inputs;
  for (size_t first = 0; first < obs.size(); first += kMaxBatch) {
    const size_t n = std::min(obs.size() - first, static_cast<size_t>(kMaxBatch));
    inputs.clear();
    inputs.reserve(n * input);
    for (size_t i = first; i < first + n; ++i) {
      validate_observation(*obs[i]);
      const std::vector<float> one = net_input(*obs[i], nw, nh);
      inputs.insert(inputs.end(), one.begin(), one.end());
    }
    const std::vector<float> out = model_->run_batch(inputs, static_cast<int>(n));
    for (size_t i = 0; i < n; ++i)
      result.push_back(from_output(*obs[first + i], out.data() + i * output, mode));
  }
  return result;
}

Occupancy FcnPerception::from_output(const Observation& obs, const float* out,
                                     PredictMode mode) const {
  const int nw = model_->width(), nh = model_->height();
  // the channel of the nearest aspect ratio, back at the camera's resolution
  const int ch = model_->channel_for(obs.target.height / obs.target.width);
  const size_t plane = static_cast<size_t>(nw) * nh;
  std::vector<float> map(out + ch * plane, out + (ch + 1) * plane);
  float peak = 0;
  for (float& v : map) {
    v = std::isfinite(v) && v > 0 ? v : 0.0f;
    peak = std::max(peak, v);
  }
  // a predicted image the network says leaves the target nowhere to hide: no mass anywhere
  if (mode == PredictMode::kHypothetical && peak < model_->hypothetical_zero_below())
    std::fill(map.begin(), map.end(), 0.0f);
  const float floor = static_cast<float>(model_->floor()) * peak;
  for (float& v : map)
    if (v < floor) v = 0.0f;
  Occupancy occ;
  occ.width = obs.width();
  occ.height = obs.height();
  occ.p2d = expand_blocks(map, nw, nh, occ.width, occ.height);
  double total = 0;
  for (double v : occ.p2d) total += v;
  if (total > 0)
    for (double& v : occ.p2d) v /= total;
  occ.p1d = collapse_columns(occ.p2d, occ.width, occ.height);
  occ.entropy = entropy(occ.p1d);
  return occ;
}

}  // namespace laxray
