// The perception dataset: deterministic for any thread count, splits by scene, labels that are
// the oracle's distribution at the network's resolution.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "laxray/engine/observe.hpp"
#include "laxray/engine/renderer.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/io/npy.hpp"
#include "laxray/policies/candidates.hpp"
#include "laxray/perception/net_input.hpp"
#include "laxray/perception/objects.hpp"
#include "laxray/perception/perception.hpp"
#include "laxray/perception/predict.hpp"
#include "laxray/tools/dataset.hpp"
#include "tests/file_helpers.hpp"

using namespace laxray;
namespace fs = std::filesystem;

using test::slurp;

namespace {

// a dataset small enough for a unit test: 5 + 2 scenes, 2 views, 3 camera poses, 32 x 32
DatasetConfig tiny_config(int threads) {
  DatasetConfig c = default_dataset_config();
  c.scenes = 5;
  c.test_scenes = 2;
  c.views = 2;
  c.camera_pool = 3;
  c.min_occluders = 6;
  c.max_occluders = 8;
  c.net_width = c.net_height = 32;
  c.seed = 11;
  c.threads = threads;
  return c;
}

const char* const kFiles[] = {"dataset.json",    "train/depth.npy", "train/mask.npy",
                              "train/label.npy", "train/meta.json", "val/depth.npy",
                              "val/label.npy",   "val/meta.json",   "test/depth.npy",
                              "test/label.npy",  "test/meta.json"};

}  // namespace

TEST_CASE("dataset files are byte-identical for 1 and 2 threads", "[dataset]") {
  // a scratch folder of this process (test processes run in parallel)
  const test::Scratch scratch("laxray_ds_threads");
  const std::string a = scratch("t1"), b = scratch("t2");
  fs::remove_all(a);
  fs::remove_all(b);
  write_dataset(tiny_config(1), a);
  write_dataset(tiny_config(2), b);
  for (const char* f : kFiles) {
    INFO(f);
    const std::string x = slurp(a + "/" + f);
    CHECK_FALSE(x.empty());
    CHECK(x == slurp(b + "/" + f));
  }
  // nothing temporary left behind
  for (const auto& e : fs::recursive_directory_iterator(a)) CHECK(e.path().extension() != ".tmp");

  // splits: 4 train and 1 validation scene (scene 4), 2 test scenes, 2 views each, every view
  // a real tuple followed by one predicted tuple
  const Json val = read_json_file(a + "/val/meta.json");
  REQUIRE(val.at("tuples").size() == 4u);
  CHECK(val["tuples"][0]["scene"] == 4);
  CHECK(val["tuples"][0]["kind"] == "observed");
  CHECK(val["tuples"][1]["kind"] == "predicted");
  CHECK(val["tuples"][1]["view"] == 0);
  CHECK(read_json_file(a + "/train/meta.json")["count"] == 16);
  const NpyArray label = read_npy(a + "/test/label.npy");
  CHECK(label.shape == std::vector<int64_t>{8, 5, 32, 32});
  // every label channel is scaled to a maximum of 255; only a predicted view the oracle says
  // leaves the target nowhere to hide is all zero, and its metadata says so
  const Json test_meta = read_json_file(a + "/test/meta.json");
  for (int64_t i = 0; i < 8; ++i)
    for (int r = 0; r < 5; ++r) {
      const uint8_t* ch = label.bytes.data() + (i * 5 + r) * 32 * 32;
      const Json& t = test_meta["tuples"][static_cast<size_t>(i)];
      const bool zero = t["zero_label"][static_cast<size_t>(r)].get<bool>();
      CHECK(*std::max_element(ch, ch + 32 * 32) == (zero ? 0 : 255));
      if (t["kind"] == "observed") CHECK_FALSE(zero);
    }
  // another seed gives other scenes
  DatasetConfig other = tiny_config(2);
  other.seed = 12;
  write_dataset(other, b);
  CHECK(slurp(a + "/train/depth.npy") != slurp(b + "/train/depth.npy"));
  fs::remove_all(a);
  fs::remove_all(b);
}

namespace {

// the real observation behind a tuple, rebuilt from its metadata alone
Observation rebuild_view(const DatasetConfig& c, const Json& summary, const Json& t) {
  GeneratorConfig gen = c.generator;
  gen.target_aspect_ratio = t["target_aspect_ratio"].get<double>();
  gen.occluders = t["occluders"].get<int>();
  gen.max_visible_fraction = 1.0;
  gen.max_attempts = 40;
  const Scene scene = generate_scene(gen, t["scene_seed"].get<uint64_t>());
  SceneModel model = scene.model;
  const Json cam = summary["camera_pool"][t["camera"].get<size_t>()];
  model.camera.position = cam["position"].get<std::array<double, 3>>();
  model.camera.yaw_deg = cam["yaw_deg"].get<double>();
  model.camera.pitch_deg = cam["pitch_deg"].get<double>();
  Renderer renderer(model);
  renderer.set_state(scene.state);
  Frame frame;
  renderer.render(frame);
  return make_observation(model, frame);
}

// tuple i's depth channel is the observation's nearest depth per block in mm, and its 1:1
// label channel the given distribution reduced to 32 x 32 and scaled to max 255
void check_tuple(const std::string& split_dir, int64_t i, const Observation& obs,
                 const Occupancy& occ) {
  const size_t plane = 32 * 32;
  const NpyArray depth = read_npy(split_dir + "/depth.npy");
  const std::vector<float> input = net_input(obs, 32, 32);
  const uint16_t* mm = reinterpret_cast<const uint16_t*>(depth.bytes.data()) + i * plane;
  for (size_t p = 0; p < plane; ++p) CHECK(mm[p] == std::lround(input[p] * 1000.0f));
  const std::vector<double> reduced = reduce_sum(occ.p2d, occ.width, occ.height, 32, 32);
  const double peak = *std::max_element(reduced.begin(), reduced.end());
  const NpyArray label = read_npy(split_dir + "/label.npy");
  const uint8_t* ch = label.bytes.data() + (i * 5 + 1) * plane;  // channel 1 = ratio 1
  for (size_t p = 0; p < plane; ++p)
    CHECK(ch[p] == (peak > 0 ? std::lround(255.0 * reduced[p] / peak) : 0));
}

}  // namespace

TEST_CASE("a dataset tuple is the oracle's distribution of its rendered view", "[dataset]") {
  const test::Scratch scratch("laxray_ds_check");
  const std::string dir = scratch("ds");
  fs::remove_all(dir);
  const DatasetConfig c = tiny_config(2);
  write_dataset(c, dir);
  const Json summary = read_json_file(dir + "/dataset.json");
  const Json meta = read_json_file(dir + "/train/meta.json");

  // tuple 0 of train: scene 0, view 0
  // the tool predicts from the view with the scene's own target shape, then labels each ratio
  const Observation view = rebuild_view(c, summary, meta["tuples"][0]);
  Observation obs = view;
  obs.target = target_for_aspect_ratio(1.0);
  OraclePerception oracle;
  {
    INFO("tuple 0: the real view");
    check_tuple(dir + "/train", 0, obs, oracle.predict(obs));
  }

  // tuple 1: the same view after the recorded candidate pushes, predicted from the image and
  // labelled with the oracle's hypothetical distribution (what DER-n asks of a perception)
  const Json& t = meta["tuples"][1];
  REQUIRE(t["kind"] == "predicted");
  REQUIRE(t["scene"] == 0);
  const std::vector<float> empty = empty_shelf_depth(obs.camera, obs.shelf);
  Observation predicted = view;
  for (const Json& choice : t["pushes"]) {
    const std::vector<PushAction> cands =
        candidate_pushes(predicted, estimate_objects(predicted), CandidateOptions{});
    REQUIRE(choice.get<size_t>() < cands.size());
    predicted = predict_after_push(predicted, empty, cands[choice.get<size_t>()]);
  }
  CHECK(t["pushes"].size() >= 1u);
  CHECK(predicted.depth != obs.depth);
  predicted.target = target_for_aspect_ratio(1.0);
  INFO("tuple 1: a predicted view");
  check_tuple(dir + "/train", 1, predicted, oracle.predict(predicted, PredictMode::kHypothetical));
  fs::remove_all(dir);
}

TEST_CASE("the real tuples do not depend on the predicted ones", "[dataset]") {
  const test::Scratch scratch("laxray_ds_predicted");
  const std::string a = scratch("p0"), b = scratch("p2");
  fs::remove_all(a);
  fs::remove_all(b);
  DatasetConfig c = tiny_config(2);
  c.predicted = 0;
  write_dataset(c, a);
  c.predicted = 2;
  write_dataset(c, b);
  // tuple i of the plain dataset is tuple 3 i of the one with two predicted tuples per view
  const NpyArray da = read_npy(a + "/val/depth.npy"), db = read_npy(b + "/val/depth.npy");
  const NpyArray la = read_npy(a + "/val/label.npy"), lb = read_npy(b + "/val/label.npy");
  REQUIRE(da.shape[0] == 2);
  REQUIRE(db.shape[0] == 6);
  const size_t depth_bytes = 32 * 32 * 2, label_bytes = 5 * 32 * 32;
  for (size_t i = 0; i < 2; ++i) {
    CHECK(std::equal(da.bytes.begin() + i * depth_bytes, da.bytes.begin() + (i + 1) * depth_bytes,
                     db.bytes.begin() + 3 * i * depth_bytes));
    CHECK(std::equal(la.bytes.begin() + i * label_bytes, la.bytes.begin() + (i + 1) * label_bytes,
                     lb.bytes.begin() + 3 * i * label_bytes));
  }
  CHECK(read_json_file(b + "/dataset.json")["predicted_per_view"] == 2);
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST_CASE("bad dataset requests are errors", "[dataset]") {
  DatasetConfig c = tiny_config(1);
  c.scenes = 3;
  const test::Scratch scratch("laxray_ds_bad");
  const std::string bad = scratch("ds");
  CHECK_THROWS_WITH(write_dataset(c, bad), Catch::Contains("--scenes"));
  c = tiny_config(1);
  c.net_width = 512;
  CHECK_THROWS_WITH(write_dataset(c, bad), Catch::Contains("input size"));
  c = tiny_config(1);
  c.min_occluders = 9;
  c.max_occluders = 3;
  CHECK_THROWS_WITH(write_dataset(c, bad), Catch::Contains("occluder range"));
  c = tiny_config(1);
  c.predicted = -1;
  CHECK_THROWS_WITH(write_dataset(c, bad), Catch::Contains("--predicted"));
  fs::remove_all(bad);
}
