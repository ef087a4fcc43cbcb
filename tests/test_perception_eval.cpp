// The paper's IoU on hand-made maps, and eval-perception's figures recomputed from the files.
#include <catch2/catch.hpp>
#include <filesystem>

#include "laxray/io/atomic_file.hpp"
#include "laxray/io/fcn_model_card.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/io/npy.hpp"
#include "laxray/perception/fcn_perception.hpp"
#include "laxray/tools/dataset.hpp"
#include "laxray/tools/perception_eval.hpp"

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

TEST_CASE("eval-perception scores real tuples with the paper's IoU, predicted ones apart",
          "[perception_eval]") {
  const std::string dir = "/tmp/laxray_pe_data";
  std::filesystem::remove_all(dir);
  // 4 train + 1 validation scene, 1 test scene, one view each, one predicted tuple per view, at
  // the committed model's 128 x 128
  DatasetConfig c = default_dataset_config();
  c.scenes = 5;
  c.test_scenes = 1;
  c.views = 1;
  c.camera_pool = 1;
  c.min_occluders = c.max_occluders = 8;
  c.seed = 3;
  c.threads = 2;
  write_dataset(c, dir);
  PerceptionEvalOptions o;
  o.data = dir;
  o.model = std::string(LAXRAY_SOURCE_DIR) + "/models/fcn.onnx";
  const Json r = evaluate_perception(o);
  const Json& val = r["splits"]["val"];
  REQUIRE(val["count"] == 1);
  REQUIRE(val["predicted"]["count"] == 1);
  CHECK(val["predicted"]["pairs_with_mass"].get<int>() +
            val["predicted"]["pairs_zero"].get<int>() ==
        5);

  // the validation IoU is tuple 0's (the real view) mean IoU over the five channels, recomputed
  // here from the files
  const auto model = load_fcn_model(o.model);
  const NpyArray depth = read_npy(dir + "/val/depth.npy"), mask = read_npy(dir + "/val/mask.npy");
  const NpyArray label = read_npy(dir + "/val/label.npy");
  const size_t plane = 128 * 128;
  std::vector<float> input(2 * plane), truth(plane);
  const uint16_t* mm = reinterpret_cast<const uint16_t*>(depth.bytes.data());
  for (size_t p = 0; p < plane; ++p) {
    input[p] = mm[p] / 1000.0f;
    input[plane + p] = mask.bytes[p] ? 1.0f : 0.0f;
  }
  const std::vector<float> out = model->run(input);
  double sum = 0;
  for (size_t k = 0; k < 5; ++k) {
    for (size_t p = 0; p < plane; ++p) truth[p] = label.bytes[k * plane + p] / 255.0f;
    sum += occupancy_iou(out.data() + k * plane, truth.data(), plane);
  }
  CHECK(val["iou"].get<double>() == Approx(sum / 5).margin(1e-12));
  CHECK(r["splits"]["test"]["count"] == 1);
  // the result names its data and model relative to the working directory, never absolutely
  const std::filesystem::path cwd = std::filesystem::current_path();
  CHECK(r["data"] == std::filesystem::path(dir).lexically_relative(cwd).string());
  CHECK(r["model"].get<std::string>().front() != '/');
  // a dataset.json field of the wrong type is one error naming it
  const Json summary = read_json_file(dir + "/dataset.json");
  auto refused = [&](const char* key, const Json& value, const std::string& expected) {
    Json bad = summary;
    bad[key] = value;
    write_file_atomic(dir + "/dataset.json", bad.dump());
    CHECK_THROWS_WITH(evaluate_perception(o), Catch::Contains(expected));
  };
  refused("width", "128", "dataset.json.width must be an integer");
  refused("aspect_ratios", Json::array({0.5, "1"}),
          "dataset.json.aspect_ratios[1] must be a number");
  write_file_atomic(dir + "/dataset.json", summary.dump());
  // and so is a tuple field of meta.json
  const Json meta = read_json_file(dir + "/val/meta.json");
  auto refused_tuple = [&](const char* key, const Json& value, const std::string& expected) {
    Json bad = meta;
    bad["tuples"][0][key] = value;
    write_file_atomic(dir + "/val/meta.json", bad.dump());
    CHECK_THROWS_WITH(evaluate_perception(o), Catch::Contains(expected));
  };
  refused_tuple("visible_fraction", "0.5",
                "tuple 0: meta.json.tuples[0].visible_fraction must be a number");
  refused_tuple("kind", "guessed",
                "meta.json.tuples[0].kind must be \"observed\" or \"predicted\"");
  write_file_atomic(dir + "/val/meta.json", meta.dump());
  CHECK_NOTHROW(evaluate_perception(o));
  std::filesystem::remove_all(dir);
}
