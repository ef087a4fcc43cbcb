// The learned perception from C++: OpenCV DNN reproduces PyTorch on the committed test vectors
// (scripts/train_fcn.py writes them with the model), the distribution it gives is a proper one,
// and bad model files are named errors.
#include <sys/wait.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/fcn_model_card.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/io/npy.hpp"
#include "laxray/io/scene_io.hpp"
#include "laxray/perception/distribution.hpp"
#include "laxray/perception/fcn_perception.hpp"
#include "laxray/perception/net_input.hpp"
#include "tests/file_helpers.hpp"
#include "tests/hand_scenes.hpp"

using namespace laxray;
namespace fs = std::filesystem;

using test::slurp;

namespace {

const std::string kModel = std::string(LAXRAY_SOURCE_DIR) + "/models/fcn.onnx";
const std::string kCard = std::string(LAXRAY_SOURCE_DIR) + "/models/fcn.json";

std::shared_ptr<const FcnModel> committed_model() {
  static const auto model = load_fcn_model(kModel);
  return model;
}

std::vector<float> floats(const NpyArray& a) {
  REQUIRE(a.dtype == "<f4");
  const float* p = reinterpret_cast<const float*>(a.bytes.data());
  return std::vector<float>(p, p + a.count());
}

// the rendered observation of a seeded six-occluder scene
Observation six_object_observation() {
  GeneratorConfig g;
  g.occluders = 6;
  return test::observe(generate_scene(g, 5));
}

// a scratch folder with a copy of the card and the given model bytes; one name per test case
// (CTest runs them in parallel)
struct ModelDir {
  std::string path;
  explicit ModelDir(const std::string& name) : path("/tmp/laxray_fcn_" + name) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~ModelDir() { fs::remove_all(path); }
  std::string model() const { return path + "/m.onnx"; }
  void write_model(const std::string& bytes) const {
    std::ofstream(model(), std::ios::binary) << bytes;
  }
  void write_card(const Json& card) const { std::ofstream(path + "/m.json") << card.dump(); }
};

}  // namespace

TEST_CASE("OpenCV DNN matches PyTorch on the committed test vectors", "[fcn]") {
  // each committed network: the first (Table I's families), the one trained on random
  // footprints (models/fcn_rf.*, scenarios/table1_fcn.json) and the one trained on stacked
  // shelves (models/fcn_stacked.*, docs/stacked.md)
  const std::string name = GENERATE(as<std::string>{}, "fcn", "fcn_rf", "fcn_stacked");
  INFO("models/" << name << ".onnx");
  const std::string root = std::string(LAXRAY_SOURCE_DIR);
  const auto model = load_fcn_model(root + "/models/" + name + ".onnx");
  const std::string vectors = root + "/tests/data/" + name + "_vectors";
  const NpyArray in = read_npy(vectors + "/input.npy");
  const NpyArray out = read_npy(vectors + "/output.npy");
  const int w = model->width(), h = model->height();
  const size_t k = model->aspect_ratios().size();
  REQUIRE(in.shape == std::vector<int64_t>{in.shape[0], 2, h, w});
  REQUIRE(out.shape == std::vector<int64_t>{in.shape[0], static_cast<int64_t>(k), h, w});
  const std::vector<float> x = floats(in), y = floats(out);
  const size_t in_size = 2u * w * h, out_size = k * w * h;
  for (int64_t i = 0; i < in.shape[0]; ++i) {
    const std::vector<float> input(x.begin() + i * in_size, x.begin() + (i + 1) * in_size);
    const std::vector<float> got = model->run(input);
    REQUIRE(got.size() == out_size);
    double worst = 0;
    for (size_t j = 0; j < out_size; ++j)
      worst = std::max(worst, static_cast<double>(std::abs(got[j] - y[i * out_size + j])));
    INFO("vector " << i);
    CHECK(worst <= 1e-4);
  }
}

TEST_CASE("the FCN perception gives a distribution at the camera's resolution", "[fcn]") {
  const Observation obs = six_object_observation();
  FcnPerception fcn(committed_model());
  const Occupancy occ = fcn.predict(obs);
  REQUIRE(occ.width == obs.width());
  REQUIRE(occ.p2d.size() == obs.pixels());
  double sum = 0;
  for (double v : occ.p2d) {
    CHECK(v >= 0);
    sum += v;
  }
  CHECK(sum == Approx(1.0));
  CHECK(occ.p1d == collapse_columns(occ.p2d, occ.width, occ.height));
  CHECK(occ.entropy == Approx(entropy(occ.p1d)));
  // deterministic: the same observation gives the same distribution
  CHECK(fcn.predict(obs).p2d == occ.p2d);
}

TEST_CASE("the card's hypothetical.zero_below empties predicted images only", "[fcn]") {
  const Observation obs = six_object_observation();
  ModelDir dir("zero_below");
  dir.write_model(slurp(kModel));
  Json card = read_json_file(kCard);

  // the channel's maximum as the network gives it
  const auto plain = load_fcn_model(kModel);
  const std::vector<float> out = plain->run(net_input(obs, plain->width(), plain->height()));
  const size_t plane = static_cast<size_t>(plain->width()) * plain->height();
  const size_t ch = static_cast<size_t>(plain->channel_for(obs.target.height / obs.target.width));
  const float peak = *std::max_element(out.begin() + ch * plane, out.begin() + (ch + 1) * plane);
  REQUIRE(peak > 0.02f);
  REQUIRE(peak < 0.98f);

  // a threshold above the peak: a predicted image gets no mass, a real one keeps its own
  card["hypothetical"] = Json{{"zero_below", peak + 0.01}};
  dir.write_card(card);
  FcnPerception above(load_fcn_model(dir.model()));
  const Occupancy hyp = above.predict(obs, PredictMode::kHypothetical);
  CHECK(std::all_of(hyp.p1d.begin(), hyp.p1d.end(), [](double v) { return v == 0; }));
  CHECK(hyp.entropy == 0);
  const Occupancy real = above.predict(obs, PredictMode::kObserved);
  CHECK(std::accumulate(real.p2d.begin(), real.p2d.end(), 0.0) == Approx(1.0));
  // below the peak both modes give the same distribution
  card["hypothetical"] = Json{{"zero_below", peak - 0.01}};
  dir.write_card(card);
  FcnPerception below(load_fcn_model(dir.model()));
  CHECK(below.predict(obs, PredictMode::kHypothetical).p2d == real.p2d);
  // the floor: output below that fraction of the peak carries no mass, the rest keeps its ratios
  card["hypothetical"] = Json{{"zero_below", 0}};
  card["floor"] = 0.5;
  dir.write_card(card);
  FcnPerception floored(load_fcn_model(dir.model()));
  const Occupancy fl = floored.predict(obs, PredictMode::kObserved);
  CHECK(std::accumulate(fl.p2d.begin(), fl.p2d.end(), 0.0) == Approx(1.0));
  const std::vector<double> ref =
      expand_blocks(std::vector<float>(out.begin() + ch * plane, out.begin() + (ch + 1) * plane),
                    plain->width(), plain->height(), obs.width(), obs.height());
  const double ref_peak = *std::max_element(ref.begin(), ref.end());
  const double fl_peak = *std::max_element(fl.p2d.begin(), fl.p2d.end());
  size_t kept = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    if (ref[i] < 0.5 * ref_peak) {
      CHECK(fl.p2d[i] == 0);
    } else {
      ++kept;
      CHECK(fl.p2d[i] / fl_peak == Approx(ref[i] / ref_peak).epsilon(1e-5));
    }
  }
  CHECK(kept > 0);
  CHECK(kept < ref.size());
  card["floor"] = -0.1;
  dir.write_card(card);
  CHECK_THROWS_WITH(load_fcn_model(dir.model()), Catch::Contains("floor must be in [0, 1)"));
  card.erase("floor");
  // a threshold that is not a number in [0, 1) is a card error
  card["hypothetical"] = Json{{"zero_below", 1.5}};
  dir.write_card(card);
  CHECK_THROWS_WITH(load_fcn_model(dir.model()), Catch::Contains("hypothetical.zero_below"));
  card["hypothetical"] = Json{{"zero_below", "high"}};
  dir.write_card(card);
  CHECK_THROWS_WITH(load_fcn_model(dir.model()), Catch::Contains("m.json: not a model card"));
}

TEST_CASE("the output channel is the nearest aspect ratio in log ratio", "[fcn]") {
  const auto model = committed_model();
  REQUIRE(model->aspect_ratios() == std::vector<double>{0.5, 1, 2, 3, 4});
  CHECK(model->channel_for(0.2) == 0);
  CHECK(model->channel_for(0.69) == 0);  // |log(0.69/0.5)| < |log(1/0.69)|
  CHECK(model->channel_for(0.72) == 1);
  CHECK(model->channel_for(1.4) == 1);  // log distance to 1 (0.336) < to 2 (0.357)
  CHECK(model->channel_for(2.4) == 2);  // log distance to 2 (0.182) < to 3 (0.223)
  CHECK(model->channel_for(2.5) == 3);  // to 3 (0.182) < to 2 (0.223)
  CHECK(model->channel_for(3.6) == 4);
  CHECK(model->channel_for(40) == 4);
}

// the card is read by io (read_fcn_model_card) into a plain struct; a card built by hand gets
// FcnModel's range checks, naming the card's path
TEST_CASE("a model card as a plain struct", "[fcn]") {
  const FcnModelCard card = read_fcn_model_card(fcn_card_path(kModel));
  CHECK(card.path == kCard);
  CHECK(card.width == committed_model()->width());
  CHECK(card.height == committed_model()->height());
  CHECK(card.aspect_ratios == committed_model()->aspect_ratios());
  const FcnModel same(kModel, card);
  CHECK(same.floor() == committed_model()->floor());
  FcnModelCard small = card;
  small.path = "by-hand.json";
  small.width = 4;
  CHECK_THROWS_WITH(FcnModel(kModel, small),
                    Catch::Contains("by-hand.json: input.shape must be [1, 2, H, W]"));
  FcnModelCard no_ratios = card;
  no_ratios.aspect_ratios.clear();
  CHECK_THROWS_WITH(FcnModel(kModel, no_ratios), Catch::Contains("1 to 64 ratios"));
}

TEST_CASE("bad model files are errors naming the file", "[fcn]") {
  const Json card = read_json_file(kCard);
  ModelDir dir("bad");
  // every message is one line (OpenCV's own reports span several)
  const auto one_line = Catch::Predicate<std::string>(
      [](const std::string& m) { return m.find('\n') == std::string::npos; }, "one line");
  auto load_error = [&] {
    try {
      (void)load_fcn_model(dir.model());
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // missing card, missing model
  CHECK_THROWS_WITH(load_fcn_model(dir.model()),
                    Catch::Contains("m.json: cannot open the model card"));
  dir.write_card(card);
  CHECK_THROWS_WITH(load_fcn_model(dir.model()),
                    Catch::Contains("m.onnx: cannot open the ONNX model"));
  // empty, garbage and truncated model files
  dir.write_model("");
  CHECK_THROWS_WITH(load_fcn_model(dir.model()),
                    Catch::Contains("m.onnx") && Catch::Contains("empty"));
  dir.write_model("this is not an ONNX protobuf");
  CHECK_THROWS_WITH(load_fcn_model(dir.model()),
                    Catch::Contains("m.onnx: not a usable ONNX model"));
  CHECK_THAT(load_error(), one_line);
  const std::string real = slurp(kModel);
  dir.write_model(real.substr(0, real.size() / 2));
  CHECK_THROWS_WITH(load_fcn_model(dir.model()),
                    Catch::Contains("m.onnx: not a usable ONNX model"));
  // the real network with cards that do not describe it
  dir.write_model(real);
  Json bad = card;
  bad["input"]["shape"] = {1, 3, 128, 128};
  dir.write_card(bad);
  CHECK_THROWS_WITH(load_fcn_model(dir.model()), Catch::Contains("m.json: not a model card"));
  bad = card;
  bad["output"]["aspect_ratios"] = {1, 2, 3};
  dir.write_card(bad);
  CHECK_THROWS_WITH(load_fcn_model(dir.model()), Catch::Contains("output is not 1x3x"));
  // an input size the network cannot take (its skips need multiples of 16)
  bad = card;
  bad["input"]["shape"] = {1, 2, 100, 100};
  dir.write_card(bad);
  CHECK_THROWS_WITH(load_fcn_model(dir.model()),
                    Catch::Contains("m.onnx: not a usable ONNX model for a 1x2x100x100 input"));
  CHECK_THAT(load_error(), one_line);
  bad = card;
  bad["output"]["aspect_ratios"] = {1, -2, 3, 4, 5};
  dir.write_card(bad);
  CHECK_THROWS_WITH(load_fcn_model(dir.model()), Catch::Contains("positive"));
  // an observation smaller than the network's input
  Observation tiny;
  tiny.camera.width = tiny.camera.height = 64;
  tiny.depth.assign(64 * 64, 0.5f);
  tiny.labels.assign(64 * 64, 0);
  tiny.target_mask.assign(64 * 64, 0);
  FcnPerception fcn(committed_model());
  CHECK_THROWS_WITH(fcn.predict(tiny), Catch::Contains("cannot be reduced"));
}

TEST_CASE("the CLI reports a missing model on one line and writes nothing", "[fcn]") {
  const std::string dir = "/tmp/laxray_fcn_cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  GeneratorConfig g;
  g.occluders = 3;
  const std::string scene = dir + "/s.json";
  write_scene_file(generate_scene(g, 1), scene);
  const test::CliRun r =
      test::run_laxray(dir, "occupancy '" + scene + "' --out '" + dir +
                                "/out' --perception fcn --fcn-model '" + dir + "/none.onnx'");
  CHECK(r.code == 1);
  const std::string& err = r.err;
  CHECK_THAT(err, Catch::Contains("none.json: cannot open the model card"));
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
  CHECK_FALSE(fs::exists(dir + "/out"));
  fs::remove_all(dir);
}

TEST_CASE("the FCN's bench rollouts record their IoU against the exact oracle", "[fcn]") {
  BenchConfig c;
  c.policies = {"scan", "dar"};
  c.occluders = {4};
  c.scenes = 2;
  c.perception = "fcn";
  c.fcn_model = kModel;
  finalize_bench_config(c);
  BenchRunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const BenchResult a = run_bench(c, one), b = run_bench(c, two);
  REQUIRE(a.rollouts.size() == 4);
  for (size_t i = 0; i < a.rollouts.size(); ++i) {
    CHECK(a.rollouts[i].perception_iou == b.rollouts[i].perception_iou);
    CHECK(a.rollouts[i].perception_iou > 0);
    CHECK(a.rollouts[i].perception_iou <= 1);
  }
  // one decision: the recorded IoU is the first observation's, computed here by hand
  c.max_actions = 1;
  c.policies = {"scan"};
  c.scenes = 1;
  const BenchResult one_step = run_bench(c, one);
  const Scene scene = generate_bench_scene(c, 4, bench_scene_seed(c.seed, 4, 0));
  const Observation obs = test::observe(scene);
  FcnPerception fcn(committed_model());
  OraclePerception oracle;
  const Occupancy f = fcn.predict(obs), o = oracle.predict(obs);
  CHECK(one_step.rollouts.at(0).perception_iou ==
        Approx(occupancy_iou(f.p2d.data(), o.p2d.data(), f.p2d.size())));
  // the oracle's own rollouts record none
  c.perception = "oracle";
  CHECK(run_bench(c, one).rollouts.at(0).perception_iou == -1);
}
