#include "laxray/tools/perception_eval.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "laxray/base/error.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/fcn_model_card.hpp"
#include "laxray/io/npy.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/perception/fcn_perception.hpp"
#include "laxray/perception/net_input.hpp"
#include "laxray/tools/dataset.hpp"

namespace laxray {

namespace {

void expect_shape(const NpyArray& a, const std::string& dtype, const std::vector<int64_t>& shape,
                  const std::string& path) {
  if (a.dtype != dtype || a.shape != shape)
    throw Error(path + ": expected dtype " + dtype + " and the dataset's shape");
}

Json split_result(const std::vector<double>& iou, const std::vector<double>& own,
                  const std::vector<uint8_t>& seen, const std::vector<double>& ratios) {
  const size_t n = own.size(), k = ratios.size();
  auto mean = [](double sum, size_t count) { return count ? sum / count : 0.0; };
  Json per_ratio = Json::object();
  double all = 0;
  for (size_t r = 0; r < k; ++r) {
    double s = 0;
    for (size_t i = 0; i < n; ++i) s += iou[i * k + r];
    all += s;
    char key[32];
    std::snprintf(key, sizeof key, "%g", ratios[r]);
    per_ratio[key] = mean(s, n);
  }
  double own_hidden = 0, own_seen = 0, own_all = 0;
  size_t n_seen = 0;
  for (size_t i = 0; i < n; ++i) {
    own_all += own[i];
    if (seen[i]) {
      own_seen += own[i];
      ++n_seen;
    } else {
      own_hidden += own[i];
    }
  }
  return Json{{"count", n},
              {"iou", mean(all, n * k)},
              {"iou_per_aspect_ratio", per_ratio},
              {"iou_own_aspect_ratio", mean(own_all, n)},
              {"iou_own_hidden_target", mean(own_hidden, n - n_seen)},
              {"iou_own_seen_target", mean(own_seen, n_seen)},
              {"hidden_target_count", n - n_seen}};
}

// the predicted tuples (DER-n's images): IoU where the oracle has mass, and how well the
// network's "nowhere to hide" (channel maximum below the card's zero_below) matches the
// oracle's all-zero labels; over (tuple, aspect ratio) pairs
Json predicted_result(const std::vector<double>& iou, const std::vector<uint8_t>& truth_zero,
                      const std::vector<float>& peak, double zero_below, size_t tuples) {
  size_t with_mass = 0, zero = 0, zero_hit = 0, false_zero = 0;  // (tuple, ratio) pairs
  double iou_sum = 0;
  for (size_t i = 0; i < iou.size(); ++i) {
    const bool said_zero = peak[i] < zero_below;
    if (truth_zero[i]) {
      ++zero;
      zero_hit += said_zero;
    } else {
      ++with_mass;
      iou_sum += iou[i];
      false_zero += said_zero;
    }
  }
  auto ratio = [](size_t a, size_t b) { return b ? static_cast<double>(a) / b : 0.0; };
  return Json{
      {"count", tuples},
      {"iou_with_mass", with_mass ? iou_sum / with_mass : 0.0},
      {"pairs_with_mass", with_mass},
      {"pairs_zero", zero},
      {"zero_below", zero_below},
      {"zero_recall", ratio(zero_hit, zero)},
      {"zero_precision", zero_hit + false_zero ? ratio(zero_hit, zero_hit + false_zero) : 1.0},
      {"false_zero_rate", ratio(false_zero, with_mass)}};
}

// dataset.json, which must name the dataset format
Json read_dataset_summary(const std::string& data) {
  Json summary = read_json_file(data + "/dataset.json");
  if (!summary.is_object() || summary.value("format", Json()) != kDatasetFormat)
    throw Error(data + "/dataset.json: not a " + std::string(kDatasetFormat) + " dataset");
  return summary;
}

// the dataset's aspect ratios, after checking that its images are the model's input size and
// its ratios the model card's
std::vector<double> check_dataset_fits_model(const std::string& data, const Json& summary,
                                             const FcnModel& model) {
  const int w = model.width(), h = model.height();
  const std::string src = data + "/dataset.json";
  if (get_int(summary, "width", src) != w || get_int(summary, "height", src) != h)
    throw Error(data + ": dataset images are not the model's " + std::to_string(w) + "x" +
                std::to_string(h) + " input");
  const Json& listed = require_key(summary, "aspect_ratios", src);
  if (!listed.is_array()) throw Error(src + ".aspect_ratios must be an array of numbers");
  std::vector<double> ratios;
  for (size_t i = 0; i < listed.size(); ++i)
    ratios.push_back(as_number(listed[i], src + ".aspect_ratios[" + std::to_string(i) + "]"));
  if (ratios != model.aspect_ratios())
    throw Error(data + ": dataset aspect ratios differ from the model card's");
  return ratios;
}

// one split's arrays and metadata
struct SplitData {
  NpyArray depth, mask, label;
  Json meta;
  int64_t total = 0;  // tuples in the split
};

// the split's files, each checked against the (w x h) input, k ratios and the tuple count
SplitData read_split(const std::string& dir, int w, int h, size_t k) {
  SplitData d;
  d.depth = read_npy(dir + "/depth.npy");
  if (d.depth.shape.size() != 3) throw Error(dir + "/depth.npy: expected (N, H, W)");
  const int64_t total = d.total = d.depth.shape[0];
  expect_shape(d.depth, "<u2", {total, h, w}, dir + "/depth.npy");
  d.mask = read_npy(dir + "/mask.npy");
  expect_shape(d.mask, "|u1", {total, h, w}, dir + "/mask.npy");
  d.label = read_npy(dir + "/label.npy");
  expect_shape(d.label, "|u1", {total, static_cast<int64_t>(k), h, w}, dir + "/label.npy");
  d.meta = read_json_file(dir + "/meta.json");
  const Json& tuples = require_key(d.meta, "tuples", dir + "/meta.json");
  if (!tuples.is_array() || static_cast<int64_t>(tuples.size()) != total)
    throw Error(dir + "/meta.json: tuple count differs from the arrays'");
  return d;
}

// the first n tuples' results, in tuple order
struct TupleScores {
  std::vector<double> iou, own;          // (n x k) per aspect ratio; (n) the tuple's own ratio
  std::vector<uint8_t> seen, predicted;  // (n)
  std::vector<uint8_t> truth_zero;       // (n x k) label channel all zero
  std::vector<float> peak;               // (n x k) network channel maximum
  std::vector<double> seconds;           // (n) network run time
  std::vector<std::string> errors;       // (n) empty where the tuple succeeded
  TupleScores(size_t n, size_t k)
      : iou(n * k),
        own(n),
        seen(n),
        predicted(n),
        truth_zero(n * k),
        peak(n * k),
        seconds(n),
        errors(n) {}
};

// what scoring a split's tuples reads: the model, the split, its meta.json tuples, the number
// of aspect ratios and the pixels per image
struct ScoreContext {
  const FcnModel& model;
  const SplitData& data;
  const Json& tuples;
  size_t k, plane;
};

// tuple i: the network run on its input, its IoU against the label per aspect ratio, and what
// its metadata says (own ratio, target seen, kind)
void score_tuple(const ScoreContext& c, int64_t i, TupleScores& s) {
  const FcnModel& model = c.model;
  const SplitData& d = c.data;
  const size_t k = c.k, plane = c.plane;
  // the network input as the dataset stores it: depth mm -> m, mask 0/1
  const uint16_t* d16 = reinterpret_cast<const uint16_t*>(d.depth.bytes.data());
  std::vector<float> input(2 * plane);
  for (size_t p = 0; p < plane; ++p) {
    input[p] = static_cast<float>(d16[static_cast<size_t>(i) * plane + p]) / 1000.0f;
    input[plane + p] = d.mask.bytes[static_cast<size_t>(i) * plane + p] ? 1.0f : 0.0f;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<float> out = model.run(input);
  s.seconds[static_cast<size_t>(i)] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<float> truth(plane);
  for (size_t r = 0; r < k; ++r) {
    const uint8_t* lab = d.label.bytes.data() + (static_cast<size_t>(i) * k + r) * plane;
    for (size_t p = 0; p < plane; ++p) truth[p] = lab[p] / 255.0f;
    const size_t ir = static_cast<size_t>(i) * k + r;
    s.iou[ir] = occupancy_iou(out.data() + r * plane, truth.data(), plane);
    s.truth_zero[ir] = *std::max_element(lab, lab + plane) == 0;
    s.peak[ir] = *std::max_element(out.data() + r * plane, out.data() + (r + 1) * plane);
  }
  const Json& t = c.tuples[static_cast<size_t>(i)];
  const std::string where = "meta.json.tuples[" + std::to_string(i) + "]";
  const int own_channel = model.channel_for(get_number(t, "target_aspect_ratio", where));
  s.own[static_cast<size_t>(i)] =
      s.iou[static_cast<size_t>(i) * k + static_cast<size_t>(own_channel)];
  s.seen[static_cast<size_t>(i)] = get_number(t, "visible_fraction", where) > 0;
  const std::string kind = t.contains("kind") ? get_string(t, "kind", where) : "observed";
  if (kind != "observed" && kind != "predicted")
    throw Error(where + ".kind must be \"observed\" or \"predicted\" (got \"" + kind + "\")");
  s.predicted[static_cast<size_t>(i)] = kind == "predicted";
}

// the split's first n tuples scored in parallel; the first failed tuple (by index) is thrown
// once all are done
TupleScores score_split(const ScoreContext& c, const std::string& dir, int64_t n, int threads) {
  TupleScores s(static_cast<size_t>(n), c.k);
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
  for (int64_t i = 0; i < n; ++i) {
    try {
      score_tuple(c, i, s);
    } catch (const std::exception& e) {
      s.errors[static_cast<size_t>(i)] = e.what();
    }
  }
  for (int64_t i = 0; i < n; ++i)
    if (!s.errors[static_cast<size_t>(i)].empty())
      throw Error(dir + ": tuple " + std::to_string(i) + ": " + s.errors[static_cast<size_t>(i)]);
  return s;
}

// observed tuples: the paper's metric; predicted ones reported apart
Json split_json(const TupleScores& s, size_t k, const std::vector<double>& ratios,
                double zero_below) {
  std::vector<double> o_iou, o_own, p_iou;
  std::vector<uint8_t> o_seen, p_zero;
  std::vector<float> p_peak;
  size_t p_count = 0;
  for (size_t i = 0; i < s.own.size(); ++i) {
    if (s.predicted[i]) {
      ++p_count;
      p_iou.insert(p_iou.end(), s.iou.begin() + i * k, s.iou.begin() + (i + 1) * k);
      p_zero.insert(p_zero.end(), s.truth_zero.begin() + i * k, s.truth_zero.begin() + (i + 1) * k);
      p_peak.insert(p_peak.end(), s.peak.begin() + i * k, s.peak.begin() + (i + 1) * k);
    } else {
      o_iou.insert(o_iou.end(), s.iou.begin() + i * k, s.iou.begin() + (i + 1) * k);
      o_own.push_back(s.own[i]);
      o_seen.push_back(s.seen[i]);
    }
  }
  Json result = split_result(o_iou, o_own, o_seen, ratios);
  if (p_count > 0)
    result["predicted"] = predicted_result(p_iou, p_zero, p_peak, zero_below, p_count);
  return result;
}

// results/perception.json's content around the per-split figures
Json perception_json(const PerceptionEvalOptions& options, const Json& summary, double run_seconds,
                     long runs, int threads, const Json& splits) {
  Json card = read_json_file(options.model.substr(0, options.model.rfind('.')) + ".json");
  return Json{{"format", "laxray.perception/1"},
              {"version", LAXRAY_VERSION},
              {"model", recorded_path(options.model)},
              {"model_parameters", card.value("parameters", 0)},
              {"data", recorded_path(options.data)},
              {"dataset_seed", summary.value("seed", 0)},
              {"metric",
               "paper VI-A: maps scaled to max 1, positives > 0.1, match within 0.2, "
               "IoU = TP / (pixels - TN); mean over tuples and the 5 aspect-ratio channels"},
              {"paper", {{"val", 0.79}, {"test", 0.53}}},
              {"ms_per_observation_network", runs ? 1e3 * run_seconds / runs : 0.0},
              {"threads", threads},
              {"splits", splits}};
}

}  // namespace

Json evaluate_perception(const PerceptionEvalOptions& options) {
  const Json summary = read_dataset_summary(options.data);
  const auto model = load_fcn_model(options.model);
  const std::vector<double> ratios = check_dataset_fits_model(options.data, summary, *model);
  const int w = model->width(), h = model->height();
  const size_t k = ratios.size(), plane = static_cast<size_t>(w) * h;
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();

  Json splits = Json::object();
  double run_seconds = 0;
  long runs = 0;
  for (const std::string& split : options.splits) {
    const std::string dir = options.data + "/" + split;
    const SplitData data = read_split(dir, w, h, k);
    const int64_t total = data.total;
    const int64_t n = options.limit > 0 ? std::min<int64_t>(options.limit, total) : total;
    const ScoreContext context{*model, data, data.meta.at("tuples"), k, plane};
    const TupleScores scores = score_split(context, dir, n, threads);
    for (double s : scores.seconds) run_seconds += s;
    runs += n;
    splits[split] = split_json(scores, k, ratios, model->hypothetical_zero_below());
  }
  return perception_json(options, summary, run_seconds, runs, threads, splits);
}

}  // namespace laxray
