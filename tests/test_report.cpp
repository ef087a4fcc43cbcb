// laxray report: every rollout re-run from its seed with the file's trace hash, one filmstrip
// image per rollout with one column per shown frame, the page's data, and clear failures that
// leave no output (a foreign trace hash, a folder that is not a report).
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "file_helpers.hpp"
#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/io/image_io.hpp"
#include "laxray/tools/report.hpp"

using namespace laxray;
namespace fs = std::filesystem;

namespace {

// a fresh scratch folder per test case
struct Scratch : test::Scratch {
  explicit Scratch(const std::string& tag) : test::Scratch("laxray_test_report_" + tag) {}
};

// a small bench result (scan, dar, der1 x 2, 6 occluders x 2 scenes) as its JSON
Json small_result() {
  BenchConfig c;
  c.policies = {"scan", "dar", "der1"};
  c.occluders = {2, 6};
  c.scenes = 2;
  BenchRunOptions o;
  o.threads = 2;
  return bench_result_json(run_bench(c, o));
}

// data.js's JSON (after "window.LAXRAY_REPORT = ", before the final ";")
Json read_data_js(const std::string& path) {
  const std::string text = test::slurp(path);
  const std::string prefix = "window.LAXRAY_REPORT = ";
  REQUIRE(text.compare(0, prefix.size(), prefix) == 0);
  const size_t end = text.rfind(';');
  REQUIRE(end != std::string::npos);
  return Json::parse(text.substr(prefix.size(), end - prefix.size()));
}

// no temporary folder left beside the report folder
bool no_leftovers(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return false;
  return true;
}

}  // namespace

TEST_CASE("report: every rollout re-run, one image column per shown frame", "[report]") {
  Scratch s("ok");
  const Json result = small_result();
  ReportOptions o;
  o.threads = 2;
  const ReportSummary sum = write_report(result, "small.json", s("rep"), o);
  const Json data = read_data_js(s("rep/data.js"));
  CHECK(data["format"] == kReportFormat);
  CHECK(data["source"] == "small.json");
  CHECK(data["cells"] == result["cells"]);
  const Json& rollouts = data["rollouts"];
  REQUIRE(rollouts.size() == result["rollouts"].size());
  CHECK(sum.rollouts == 12);
  long frames = 0, pushes = 0;
  const int w = data["frame"]["width"], h = data["frame"]["height"], gap = data["frame"]["gap"];
  CHECK(gap == kReportFrameGap);
  for (size_t i = 0; i < rollouts.size(); ++i) {
    const Json& r = rollouts[i];
    const Json& rec = result["rollouts"][i];
    CHECK(r["trace_hash"] == rec["trace_hash"]);
    CHECK(r["steps"] == rec["steps"]);
    CHECK(r["scene_seed"] == std::to_string(rec["scene_seed"].get<uint64_t>()));
    // one frame per push, then the final view (or the decision that found no push)
    const Json& f = r["frames"];
    const size_t n = f.size(), steps = r["steps"].get<size_t>();
    REQUIRE(n == steps + 1);
    for (size_t t = 0; t < steps; ++t) {
      CHECK(f[t]["kind"] == "push");
      CHECK(f[t].contains("score"));
      if (t > 0) CHECK(f[t]["visible"] == f[t - 1]["visible_after"]);
    }
    CHECK(f[n - 1]["kind"] == (r["termination"] == "no_action" ? "no_action" : "final"));
    const Image8 img = read_png8(s("rep/" + r["image"].get<std::string>()), 3);
    CHECK(img.width == static_cast<int>(n) * w + static_cast<int>(n - 1) * gap);
    CHECK(img.height == h);
    frames += static_cast<long>(n);
    pushes += static_cast<long>(steps);
  }
  CHECK(sum.frames == frames);
  CHECK(pushes > 0);
  for (const char* page : {"index.html", "report.js", "report.css"})
    CHECK(!test::slurp(s(std::string("rep/") + page)).empty());
  CHECK(no_leftovers(s.dir));

  // an earlier report is replaced
  REQUIRE_NOTHROW(write_report(result, "small.json", s("rep"), o));
  CHECK(read_data_js(s("rep/data.js"))["rollouts"].size() == rollouts.size());
  CHECK(no_leftovers(s.dir));
}

TEST_CASE("report: a foreign trace hash or output folder is an error and writes nothing",
          "[report]") {
  Scratch s("bad");
  Json result = small_result();
  Json tampered = result;
  tampered["rollouts"][5]["trace_hash"] = "0123456789abcdef";
  try {
    write_report(tampered, "t.json", s("rep"), {});
    FAIL("no error");
  } catch (const Error& e) {
    const std::string m = e.what();
    CHECK(m.find("t.json: rollout (dar, 2 occluders, scene 1)") != std::string::npos);
    CHECK(m.find("0123456789abcdef") != std::string::npos);
    CHECK(m.find("another build") != std::string::npos);
  }
  CHECK(!fs::exists(s("rep")));
  CHECK(no_leftovers(s.dir));

  // a record whose seed is not its scene's
  Json reseeded = result;
  reseeded["rollouts"][0]["scene_seed"] = 12345;
  CHECK_THROWS_WITH(write_report(reseeded, "t.json", s("rep"), {}),
                    Catch::Contains("has another scene seed"));
  CHECK(!fs::exists(s("rep")));

  // a policy this build does not know
  Json renamed = result;
  renamed["config"]["policies"][1] = "no_such_policy";
  CHECK_THROWS_WITH(write_report(renamed, "t.json", s("rep"), {}),
                    Catch::StartsWith("t.json: ") && Catch::Contains("no_such_policy"));
  CHECK(!fs::exists(s("rep")));

  // a folder with other files is never replaced
  fs::create_directories(s("other"));
  test::write_text(s("other/notes.txt"), "keep me");
  CHECK_THROWS_WITH(write_report(result, "r.json", s("other"), {}),
                    Catch::Contains("holds something other than a report"));
  CHECK(test::slurp(s("other/notes.txt")) == "keep me");

  // the CLI: one error line, exit status 1
  test::write_text(s("t.json"), tampered.dump());
  const test::CliRun run =
      test::run_laxray(s.dir.string(), "report '" + s("t.json") + "' --out '" + s("rep") + "' -q");
  CHECK(run.code == 1);
  CHECK(run.err.rfind("laxray: error: ", 0) == 0);
  CHECK(run.err.find('\n') == run.err.size() - 1);
  CHECK(!fs::exists(s("rep")));
}
