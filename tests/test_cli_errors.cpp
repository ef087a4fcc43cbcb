// The laxray CLI on bad inputs: every failure exits non-zero with one line on stderr naming the
// field or file, and leaves no output file. Also the good paths and --help.
#include <stdlib.h>
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>
#include <string>

#include "laxray/engine/generator.hpp"
#include "laxray/io/image_io.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/io/scene_io.hpp"
#include "tests/file_helpers.hpp"

using namespace laxray;
namespace fs = std::filesystem;

using test::slurp;
using test::write_text;

namespace {

// a per-test folder: work/ for the CLI's inputs and outputs, io/ for captured stdout/stderr
struct TempDir {
  std::string path, work;
  TempDir() {
    char name[] = "/tmp/laxray_cli_XXXXXX";
    REQUIRE(::mkdtemp(name) != nullptr);
    path = name;
    work = path + "/work";
    fs::create_directories(work);
    fs::create_directories(path + "/io");
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return work + "/" + name; }
};

using Result = test::CliRun;

// run `laxray <args>` with no stdin, capturing both streams (outside the work folder)
Result run(const TempDir& dir, const std::string& args) {
  return test::run_laxray(dir.path + "/io", args);
}

// no file at `output`, and no temporary left beside it in the work folder
void check_nothing_written(const TempDir& dir, const std::string& output) {
  CHECK_FALSE(fs::exists(output));
  for (const auto& e : fs::recursive_directory_iterator(dir.work))
    CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
}

// a failure: non-zero exit, exactly one line on stderr holding every part, no output
void check_failure(const TempDir& dir, const Result& r, std::initializer_list<std::string> parts,
                   const std::string& output) {
  INFO("stderr: " << r.err);
  CHECK(r.code != 0);
  CHECK(r.code != 2);  // 2 is an internal error, not a reported bad input
  REQUIRE_FALSE(r.err.empty());
  CHECK(r.err.back() == '\n');
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  for (const std::string& p : parts) CHECK_THAT(r.err, Catch::Contains(p));
  check_nothing_written(dir, output);
}

Json base_scene() {
  return test::three_object_scene();
}

// a bad scene file makes both `render` and `push` fail the same way, writing nothing
void check_bad_scene(const std::string& text, std::initializer_list<std::string> parts) {
  TempDir dir;
  const std::string in = dir.file("bad.json");
  write_text(in, text);
  const Result render = run(dir, "render '" + in + "' --out '" + dir.file("out") + "'");
  check_failure(dir, render, parts, dir.file("out"));
  CHECK_THAT(render.err, Catch::Contains("bad.json"));
  const Result push =
      run(dir, "push '" + in + "' --object 1 --distance 0.05 -o '" + dir.file("pushed.json") + "'");
  check_failure(dir, push, parts, dir.file("pushed.json"));
  CHECK_THAT(push.err, Catch::Contains("bad.json"));
}

}  // namespace

TEST_CASE("cli: the base scene is accepted", "[cli]") {
  TempDir dir;
  write_text(dir.file("scene.json"), base_scene().dump(1));
  const Result r =
      run(dir, "render '" + dir.file("scene.json") + "' --out '" + dir.file("out") + "'");
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(r.err.empty());
}

TEST_CASE("cli: malformed and truncated JSON", "[cli]") {
  check_bad_scene("{ not json", {"malformed JSON"});
  const std::string good = base_scene().dump(1);
  check_bad_scene(good.substr(0, good.size() / 2), {"malformed JSON"});
  check_bad_scene("", {"malformed JSON"});
  check_bad_scene("[1, 2, 3]", {"JSON object"});
}

TEST_CASE("cli: missing keys and wrong types name the field", "[cli]") {
  Json j = base_scene();
  j.erase("shelf");
  check_bad_scene(j.dump(), {"missing key", ".shelf"});
  j = base_scene();
  j["objects"][1].erase("pose");
  check_bad_scene(j.dump(), {"missing key", "objects[1].pose"});
  j = base_scene();
  j["objects"][1]["height"] = "0.1";
  check_bad_scene(j.dump(), {"objects[1].height", "number"});
  j = base_scene();
  j["camera"]["width"] = 256.5;
  check_bad_scene(j.dump(), {"camera.width", "integer"});
  j = base_scene();
  j["objects"] = Json::object();
  check_bad_scene(j.dump(), {"objects", "array"});
  j = base_scene();
  j["objects"][2]["kind"] = "sphere";
  check_bad_scene(j.dump(), {"objects[2].kind", "sphere"});
}

TEST_CASE("cli: unknown format version", "[cli]") {
  Json j = base_scene();
  j["format"] = "laxray.scene/2";
  check_bad_scene(j.dump(), {"unknown format", "laxray.scene/2"});
  j.erase("format");
  check_bad_scene(j.dump(), {"missing key", "format"});
}

TEST_CASE("cli: non-positive and non-finite sizes", "[cli]") {
  Json j = base_scene();
  j["shelf"]["width"] = 0;
  check_bad_scene(j.dump(), {"shelf.width", "positive"});
  j = base_scene();
  j["objects"][1]["height"] = -0.1;
  check_bad_scene(j.dump(), {"objects[1].height", "positive"});
  j = base_scene();
  j["blade_thickness"] = -0.01;
  check_bad_scene(j.dump(), {"blade_thickness"});
  // JSON has no NaN literal: null and strings stand in for it
  j = base_scene();
  j["shelf"]["depth"] = nullptr;
  check_bad_scene(j.dump(), {"shelf.depth", "number"});
  j = base_scene();
  j["shelf"]["depth"] = "NaN";
  check_bad_scene(j.dump(), {"shelf.depth", "number"});
  j = base_scene();
  j["objects"][1]["pose"][0] = "nan";
  check_bad_scene(j.dump(), {"objects[1].pose", "number"});
  // NaN as a bare word is not JSON at all
  j = base_scene();
  j["shelf"]["depth"] = "__NAN__";
  std::string text = j.dump();
  text.replace(text.find("\"__NAN__\""), 9, "NaN");
  check_bad_scene(text, {"malformed JSON"});
}

// 1e400 does not fit a double; nlohmann 3.11 throws out_of_range.406, not parse_error, and
// read_json_file must still turn it into a one-line laxray::Error naming the file
TEST_CASE("cli: a number too large for a double is a bad input naming the file", "[cli]") {
  Json j = base_scene();
  j["shelf"]["depth"] = "__HUGE__";
  std::string text = j.dump();
  text.replace(text.find("\"__HUGE__\""), 10, "1e400");
  TempDir dir;
  write_text(dir.file("huge.json"), text);
  const Result r =
      run(dir, "render '" + dir.file("huge.json") + "' --out '" + dir.file("out") + "'");
  INFO(r.err);
  CHECK(r.code == 1);
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  CHECK_THAT(r.err, Catch::Contains("huge.json"));
  check_nothing_written(dir, dir.file("out"));
}

TEST_CASE("cli: invalid scenes", "[cli]") {
  // overlapping: the 16-gon moved onto the cuboid
  Json j = base_scene();
  j["objects"][2]["pose"] = {-0.1, 0.1, 0.0};
  check_bad_scene(j.dump(), {"objects[1] and objects[2] overlap"});
  // outside the shelf
  j = base_scene();
  j["objects"][1]["pose"] = {1.0, 0.1, 0.0};
  check_bad_scene(j.dump(), {"objects[1]", "outside the shelf"});
  j = base_scene();
  j["objects"][1]["pose"] = {0.0, -0.05, 0.0};
  check_bad_scene(j.dump(), {"objects[1]", "outside the shelf"});
  // zero and two targets
  j = base_scene();
  j["objects"][0]["kind"] = "cuboid";
  check_bad_scene(j.dump(), {"exactly one", "found 0"});
  j = base_scene();
  j["objects"][1]["kind"] = "target";
  check_bad_scene(j.dump(), {"exactly one", "found 2"});
  // a clockwise footprint
  j = base_scene();
  j["objects"][1]["footprint"] = {{-0.02, -0.02}, {-0.02, 0.02}, {0.02, 0.02}, {0.02, -0.02}};
  check_bad_scene(j.dump(), {"objects[1].footprint", "convex"});
  // taller than the shelf
  j = base_scene();
  j["objects"][2]["height"] = 0.5;
  check_bad_scene(j.dump(), {"objects[2].height", "shelf height"});
}

TEST_CASE("cli: missing input file", "[cli]") {
  TempDir dir;
  const Result r =
      run(dir, "render '" + dir.file("nope.json") + "' --out '" + dir.file("out") + "'");
  check_failure(dir, r, {"nope.json", "cannot open"}, dir.file("out"));
  const Result p = run(dir, "push '" + dir.file("nope.json") + "' --object 1 --distance 0.1 -o '" +
                                dir.file("o.json") + "'");
  check_failure(dir, p, {"nope.json"}, dir.file("o.json"));
}

TEST_CASE("cli: impossible generation request", "[cli]") {
  TempDir dir;
  const Result r = run(dir, "scene -n 150 -s 1 -o '" + dir.file("gen.json") + "'");
  check_failure(dir, r, {"generator", "150"}, dir.file("gen.json"));
  const Result neg = run(dir, "scene -n -1 -s 1 -o '" + dir.file("gen.json") + "'");
  check_failure(dir, neg, {"occluders"}, dir.file("gen.json"));
  // a generator config with an unknown key names the key and the file
  write_text(dir.file("cfg.json"), R"({"generator": {"occluder": 3}})");
  const Result cfg = run(dir, "scene -n 2 -s 1 --config '" + dir.file("cfg.json") + "' -o '" +
                                  dir.file("gen.json") + "'");
  check_failure(dir, cfg, {"occluder", "cfg.json"}, dir.file("gen.json"));
}

TEST_CASE("cli: bad push requests", "[cli]") {
  TempDir dir;
  const std::string in = dir.file("scene.json"), out = dir.file("pushed.json");
  write_text(in, base_scene().dump(1));
  const Result unknown = run(dir, "push '" + in + "' --object 99 --distance 0.05 -o '" + out + "'");
  check_failure(dir, unknown, {"object id 99"}, out);
  const Result negative =
      run(dir, "push '" + in + "' --object -3 --distance 0.05 -o '" + out + "'");
  check_failure(dir, negative, {"object id -3"}, out);
  const Result target = run(dir, "push '" + in + "' --object 0 --distance 0.05 -o '" + out + "'");
  check_failure(dir, target, {"target"}, out);
  const Result nan = run(dir, "push '" + in + "' --object 1 --distance nan -o '" + out + "'");
  CHECK(nan.code != 0);
  CHECK_THAT(nan.err, Catch::Contains("distance"));
  check_nothing_written(dir, out);
  // a usage error (missing --distance) names the option; CLI11 adds a hint line
  const Result usage = run(dir, "push '" + in + "' --object 1 -o '" + out + "'");
  CHECK(usage.code != 0);
  CHECK_THAT(usage.err, Catch::Contains("--distance"));
  check_nothing_written(dir, out);
  // the input is untouched by all of this
  CHECK(Json::parse(slurp(in)) == base_scene());
}

// root ignores permissions, so "unwritable" is a path below a regular file
TEST_CASE("cli: unwritable output folder", "[cli]") {
  TempDir dir;
  const std::string in = dir.file("scene.json"), blocker = dir.file("file");
  write_text(in, base_scene().dump(1));
  write_text(blocker, "not a folder");
  const Result render = run(dir, "render '" + in + "' --out '" + blocker + "/out'");
  check_failure(dir, render, {blocker + "/out", "output folder"}, blocker + "/out");
  const Result scene = run(dir, "scene -n 2 -s 1 -o '" + blocker + "/gen.json'");
  check_failure(dir, scene, {blocker + "/gen.json", "cannot write"}, blocker + "/gen.json");
  const Result push =
      run(dir, "push '" + in + "' --object 1 --distance 0.05 -o '" + blocker + "/p.json'");
  check_failure(dir, push, {blocker + "/p.json", "cannot write"}, blocker + "/p.json");
  const Result missing = run(dir, "scene -n 2 -s 1 -o '" + dir.file("no/such/dir/gen.json") + "'");
  check_failure(dir, missing, {"gen.json"}, dir.file("no/such/dir/gen.json"));
  CHECK(slurp(blocker) == "not a folder");
}

// good paths: scene, render, push

TEST_CASE("cli: scene writes the library's scene", "[cli]") {
  TempDir dir;
  const std::string out = dir.file("s.json");
  const Result r = run(dir, "scene -n 4 -s 3 -o '" + out + "'");
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.empty());
  CHECK_THAT(r.out, Catch::Contains("wrote") && Catch::Contains("5 objects"));
  const Scene s = read_scene_file(out);
  CHECK(s.model.object_count() == 5);
  GeneratorConfig c;
  c.occluders = 4;
  CHECK(slurp(out) == scene_to_json(generate_scene(c, 3)).dump(1) + "\n");
  // the scenario file of defaults gives the same scene
  const std::string out2 = dir.file("s2.json");
  const Result r2 = run(dir, "scene -n 4 -s 3 --config '" + std::string(LAXRAY_SOURCE_DIR) +
                                 "/scenarios/generator_default.json' -o '" + out2 + "'");
  INFO(r2.err);
  REQUIRE(r2.code == 0);
  CHECK(slurp(out2) == slurp(out));
  // long option names
  const Result r3 = run(dir, "scene --occluders 4 --seed 3 --out '" + dir.file("s3.json") + "'");
  REQUIRE(r3.code == 0);
  CHECK(slurp(dir.file("s3.json")) == slurp(out));
}

TEST_CASE("cli: render writes depth, segmentation, colour and render.json", "[cli]") {
  TempDir dir;
  const std::string scene = dir.file("s.json"), out = dir.file("frames/a");
  REQUIRE(run(dir, "scene -n 4 -s 5 -o '" + scene + "'").code == 0);
  const Result r = run(dir, "render '" + scene + "' --out '" + out + "'");
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("target visible fraction"));
  for (const char* f : {"depth.png", "seg.png", "rgb.png", "render.json"})
    CHECK(fs::is_regular_file(out + "/" + f));
  const Json info = read_json_file(out + "/render.json");
  REQUIRE(info.contains("target_visible_fraction"));
  CHECK(info["target_visible_fraction"].is_number());
  CHECK(info["target_visible_fraction"].get<double>() == 0.0);  // generated hidden
  CHECK(info["width"] == 256);
  CHECK(info["height"] == 256);
  CHECK(info["target_object"] == 0);
  CHECK(info["target_alone_pixels"].get<int>() > 0);
  int w = 0, h = 0;
  const std::vector<float> depth = read_depth_png(out + "/depth.png", w, h);
  CHECK(w == 256);
  CHECK(h == 256);
  float max_depth = 0;
  for (float d : depth) max_depth = std::max(max_depth, d);
  CHECK(max_depth > 0.9f);  // the back board is ~1.01 m away
  CHECK(max_depth < 1.2f);
  const Image8 seg = read_png8(out + "/seg.png", 1);
  std::set<int> ids(seg.data.begin(), seg.data.end());
  CHECK(ids.count(1) == 1);
  CHECK(*ids.rbegin() <= 6);  // 2 + object index, 5 objects
  CHECK(ids.count(2) == 0);   // the target is hidden
  const Image8 rgb = read_png8(out + "/rgb.png", 3);
  CHECK(rgb.width == 256);
  CHECK(rgb.data.size() == 256u * 256u * 3u);
}

TEST_CASE("cli: push prints the distance moved and writes a valid scene", "[cli]") {
  TempDir dir;
  const std::string in = dir.file("scene.json"), out = dir.file("pushed.json");
  write_text(in, base_scene().dump(1));
  const Result r = run(dir, "push '" + in + "' --object 1 --distance 0.05 -o '" + out + "'");
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK_THAT(r.out, Catch::Contains("moved 0.050000 m") && Catch::Contains("completed"));
  const Scene s = read_scene_file(out);
  CHECK(s.state.x[1] == Approx(-0.05).margin(1e-12));
  // to the left wall: 0.13 of the 1 m asked for, signed like the request
  const Result w = run(dir, "push '" + out + "' --object 1 --distance -1 -o '" + out + "'");
  INFO(w.err);
  REQUIRE(w.code == 0);
  CHECK_THAT(w.out, Catch::Contains("moved -0.180000 m") && Catch::Contains("wall"));
  CHECK(read_scene_file(out).state.x[1] == Approx(-0.23).margin(1e-12));
  // to the right: the cuboid meets the 16-gon and carries it to the right wall
  const Result c = run(dir, "push '" + in + "' --object 1 --distance 0.5 -o '" + out + "'");
  REQUIRE(c.code == 0);
  CHECK_THAT(c.out, Catch::Contains("objects moved: 2") && Catch::Contains("wall"));
  validate_scene(read_scene_file(out));
}

TEST_CASE("cli: --help and --version", "[cli]") {
  TempDir dir;
  const Result top = run(dir, "--help");
  CHECK(top.code == 0);
  CHECK_THAT(top.out,
             Catch::Contains("scene") && Catch::Contains("render") && Catch::Contains("push"));
  const Result scene = run(dir, "scene --help");
  CHECK(scene.code == 0);
  CHECK_THAT(scene.out, Catch::Contains("--occluders") && Catch::Contains("--seed"));
  const Result render = run(dir, "render --help");
  CHECK(render.code == 0);
  CHECK_THAT(render.out, Catch::Contains("--out"));
  const Result push = run(dir, "push --help");
  CHECK(push.code == 0);
  CHECK_THAT(push.out, Catch::Contains("--distance") && Catch::Contains("--object"));
  const Result version = run(dir, "--version");
  CHECK(version.code == 0);
  CHECK_THAT(version.out, Catch::Contains(LAXRAY_VERSION));
  // no subcommand, or an unknown one: a usage error
  CHECK(run(dir, "").code != 0);
  CHECK(run(dir, "fly").code != 0);
}

// `rollout --config` replays a protocol's rollout exactly as `bench` ran it: the same trace
// hash, under non-default rules (our earlier protocol's), with its trace and filmstrip
TEST_CASE("cli: rollout --config replays the bench's rollout", "[cli]") {
  TempDir dir;
  const std::string scenario = dir.file("protocol.json");
  write_text(scenario, R"({"policies": ["scan", "dar"], "occluders": [4], "scenes": 3,
    "seed": 5, "generator": {"view_cone_probability": 0.5, "min_gap": 0.01,
    "target_contact": "stops"}, "candidates": {"blade_margin": true, "futile_memory": true}})");
  const Result bench =
      run(dir, "bench --config '" + scenario + "' --quiet -o '" + dir.file("r.json") + "'");
  INFO(bench.err);
  REQUIRE(bench.code == 0);
  const Json result = Json::parse(slurp(dir.file("r.json")));
  REQUIRE(result["rollouts"].size() == 6);
  for (const Json& rec : result["rollouts"]) {
    const std::string out = dir.file("replay");
    const Result r = run(dir, "rollout --config '" + scenario + "' --policy " +
                                  rec["policy"].get<std::string>() + " --occluders 4 --scene " +
                                  std::to_string(rec["scene"].get<int>()) + " --out '" + out + "'");
    INFO(r.err);
    REQUIRE(r.code == 0);
    const Json trace = Json::parse(slurp(out + "/trace.json"));
    CHECK(trace["trace_hash"] == rec["trace_hash"]);
    CHECK(trace["protocol"]["scene_seed"] == rec["scene_seed"]);
    CHECK(trace["success"] == rec["success"]);
    CHECK(fs::file_size(out + "/filmstrip.png") > 100);
    // the scene written beside the trace is the bench's scene, with its push rule
    const Scene scene = read_scene_file(out + "/scene.json");
    CHECK(scene.model.target_contact == SceneModel::TargetContact::kStops);
    fs::remove_all(out);
  }
  // bad combinations: one line each, nothing written
  const std::string out = dir.file("bad");
  check_failure(dir,
                run(dir, "rollout --config '" + scenario + "' --policy dar --out '" + out + "'"),
                {"--occluders", "--scene"}, out);
  check_failure(dir,
                run(dir, "rollout --config '" + scenario +
                             "' --policy dar --occluders 6 --scene 0 --out '" + out + "'"),
                {"--occluders 6", "protocol.json"}, out);
  check_failure(dir,
                run(dir, "rollout --config '" + scenario +
                             "' --policy dar --occluders 4 --scene 3 --out '" + out + "'"),
                {"--scene 3", "0..2"}, out);
  check_failure(dir,
                run(dir, "rollout --config '" + scenario +
                             "' --policy dar --occluders 4 --scene 0 --der-entropy paper --out '" +
                             out + "'"),
                {"--der-entropy", "--config"}, out);
  check_failure(dir,
                run(dir, "rollout --config '" + scenario +
                             "' --policy nosuch --occluders 4 --scene 0 --out '" + out + "'"),
                {"nosuch"}, out);
}
