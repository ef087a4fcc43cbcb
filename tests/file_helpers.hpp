#pragma once
// Small file helpers shared by the test files that read results back, write bad inputs or run
// the command-line tool.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "laxray/io/scene_io.hpp"

namespace laxray::test {

// the whole file as bytes ("" when it cannot be read)
inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// a fresh scratch folder per test case, removed afterwards; its name has the process id
// (test cases may run in parallel processes); s("name") is a path inside it
struct Scratch {
  std::filesystem::path dir;
  explicit Scratch(const std::string& name) {
    dir = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  std::string operator()(const std::string& name) const { return (dir / name).string(); }
};

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

// `laxray <args>` run with no stdin: its exit status and both streams, captured through two
// files in `scratch_dir` that are removed again (so a test can check what else was written)
struct CliRun {
  int code = -1;
  std::string out, err;
};
inline CliRun run_laxray(const std::string& scratch_dir, const std::string& args) {
  const std::string out = scratch_dir + "/.laxray_stdout", err = scratch_dir + "/.laxray_stderr";
  const std::string cmd =
      std::string("'") + LAXRAY_CLI + "' " + args + " >'" + out + "' 2>'" + err + "' </dev/null";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::remove(out.c_str());
  std::remove(err.c_str());
  return r;
}

// a small valid scene: the target (object 0) at the back, a 0.04 cuboid (1) at (-0.1, 0.1),
// a 16-gon (2) at (0.1, 0.1)
inline Json three_object_scene() {
  Scene s;
  s.model.add_object(ObjectKind::kTarget, box_footprint(0.07, 0.07), 0.07, {30, 200, 60});
  s.model.add_object(ObjectKind::kCuboid, box_footprint(0.04, 0.04), 0.1, {200, 60, 50});
  s.model.add_object(ObjectKind::kCylinder, regular_polygon_footprint(0.03, 16), 0.15,
                     {60, 90, 200});
  s.state = {{0.0, -0.1, 0.1}, {0.4, 0.1, 0.1}, {0, 0, 0}};
  validate_scene(s);
  return scene_to_json(s);
}

}  // namespace laxray::test
