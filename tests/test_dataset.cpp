// The perception dataset: deterministic for any thread count, splits by scene, labels that are
// the oracle's distribution at the network's resolution.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/dataset.hpp"
#include "engine/json_util.hpp"
#include "engine/npy.hpp"
#include "engine/observe.hpp"
#include "engine/renderer.hpp"
#include "policies/net_input.hpp"
#include "policies/perception.hpp"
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
  const std::string a = "/tmp/laxray_ds_t1", b = "/tmp/laxray_ds_t2";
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

  // splits: 4 train and 1 validation scene (scene 4), 2 test scenes, 2 views each
  const Json val = read_json_file(a + "/val/meta.json");
  REQUIRE(val.at("tuples").size() == 2u);
  CHECK(val["tuples"][0]["scene"] == 4);
  CHECK(read_json_file(a + "/train/meta.json")["count"] == 8);
  const NpyArray label = read_npy(a + "/test/label.npy");
  CHECK(label.shape == std::vector<int64_t>{4, 5, 32, 32});
  // every label channel is scaled to a maximum of 255 (the oracle always has mass)
  for (int64_t i = 0; i < 4 * 5; ++i) {
    const uint8_t* ch = label.bytes.data() + i * 32 * 32;
    CHECK(*std::max_element(ch, ch + 32 * 32) == 255);
  }
  // another seed gives other scenes
  DatasetConfig other = tiny_config(2);
  other.seed = 12;
  write_dataset(other, b);
  CHECK(slurp(a + "/train/depth.npy") != slurp(b + "/train/depth.npy"));
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST_CASE("a dataset tuple is the oracle's distribution of its rendered view", "[dataset]") {
  const std::string dir = "/tmp/laxray_ds_check";
  fs::remove_all(dir);
  const DatasetConfig c = tiny_config(2);
  write_dataset(c, dir);
  const Json summary = read_json_file(dir + "/dataset.json");
  const Json t = read_json_file(dir + "/train/meta.json")["tuples"][0];

  // rebuild tuple 0 of train: scene 0, its view 0's camera from the pool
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
  Observation obs = make_observation(model, frame);

  // the depth channel: nearest depth per block in mm
  const NpyArray depth = read_npy(dir + "/train/depth.npy");
  const std::vector<float> input = net_input(obs, 32, 32);
  const uint16_t* mm = reinterpret_cast<const uint16_t*>(depth.bytes.data());
  for (size_t i = 0; i < 32 * 32; ++i) CHECK(mm[i] == std::lround(input[i] * 1000.0f));

  // the 1:1 label channel: the oracle's p2d reduced to 32 x 32, scaled to max 255
  obs.target = target_for_aspect_ratio(1.0);
  OraclePerception oracle;
  const Occupancy occ = oracle.predict(obs);
  const std::vector<double> reduced = reduce_sum(occ.p2d, occ.width, occ.height, 32, 32);
  const double peak = *std::max_element(reduced.begin(), reduced.end());
  const NpyArray label = read_npy(dir + "/train/label.npy");
  const uint8_t* ch = label.bytes.data() + 1 * 32 * 32;  // channel 1 = ratio 1
  for (size_t i = 0; i < 32 * 32; ++i) CHECK(ch[i] == std::lround(255.0 * reduced[i] / peak));
  fs::remove_all(dir);
}

TEST_CASE("bad dataset requests are errors", "[dataset]") {
  DatasetConfig c = tiny_config(1);
  c.scenes = 3;
  CHECK_THROWS_WITH(write_dataset(c, "/tmp/laxray_ds_bad"), Catch::Contains("--scenes"));
  c = tiny_config(1);
  c.net_width = 512;
  CHECK_THROWS_WITH(write_dataset(c, "/tmp/laxray_ds_bad"), Catch::Contains("input size"));
  c = tiny_config(1);
  c.min_occluders = 9;
  c.max_occluders = 3;
  CHECK_THROWS_WITH(write_dataset(c, "/tmp/laxray_ds_bad"), Catch::Contains("occluder range"));
  fs::remove_all("/tmp/laxray_ds_bad");
}
