// Durable result files: a regular file is fsynced before the rename and its folder after it
// (seen through fsync/rename wrappers in this test binary); a FIFO, /dev/stdout or a symlink is
// written through, never renamed over; recorded paths are relative to the working directory.
#include <dlfcn.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "file_helpers.hpp"
#include "laxray/base/error.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/io/npy.hpp"

using namespace laxray;
namespace fs = std::filesystem;

namespace {

// the calls that reach the wrappers below while `recording` is on: "fsync PATH", "rename A B"
std::mutex events_mutex;
bool recording = false;
std::vector<std::string> events;

void record(const std::string& event) {
  std::lock_guard<std::mutex> lock(events_mutex);
  if (recording) events.push_back(event);
}

std::vector<std::string> recorded() {
  std::lock_guard<std::mutex> lock(events_mutex);
  recording = false;
  return events;
}

void start_recording() {
  std::lock_guard<std::mutex> lock(events_mutex);
  events.clear();
  recording = true;
}

// the file a descriptor names, from /proc
std::string fd_path(int fd) {
  char buf[4096];
  const std::string link = "/proc/self/fd/" + std::to_string(fd);
  const ssize_t n = ::readlink(link.c_str(), buf, sizeof buf - 1);
  return n > 0 ? std::string(buf, static_cast<size_t>(n)) : "?";
}

// a fresh scratch folder (its canonical path, as /proc names files)
struct Scratch {
  fs::path dir;
  explicit Scratch(const std::string& tag) {
    dir = fs::temp_directory_path() /
          ("laxray_test_atomic_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    dir = fs::canonical(dir);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string operator()(const std::string& name) const { return (dir / name).string(); }
};

// read a FIFO to its end on another thread while the test writes it
struct FifoReader {
  std::string text;
  std::thread thread;
  explicit FifoReader(const std::string& path)
      : thread([this, path] { text = test::slurp(path); }) {}
  std::string finish() {
    thread.join();
    return text;
  }
};

}  // namespace

// wrappers of the C library's fsync and rename that write_file_atomic and NpyRecordWriter reach
// when linked into this binary; they record the call, then forward it
extern "C" int fsync(int fd) {
  record("fsync " + fd_path(fd));
  using Fn = int (*)(int);
  static const Fn real = reinterpret_cast<Fn>(::dlsym(RTLD_NEXT, "fsync"));
  return real(fd);
}

extern "C" int rename(const char* from, const char* to) noexcept {
  record(std::string("rename ") + from + " " + to);
  using Fn = int (*)(const char*, const char*);
  static const Fn real = reinterpret_cast<Fn>(::dlsym(RTLD_NEXT, "rename"));
  return real(from, to);
}

TEST_CASE("atomic file: synced temporary file, rename, synced folder", "[atomic_file]") {
  Scratch s("sync");
  const std::string path = s("r.json"), tmp = path + ".tmp." + std::to_string(::getpid());
  test::write_text(path, "old\n");
  start_recording();
  write_file_atomic(path, "new\n");
  const std::vector<std::string> seen = recorded();
  CHECK(seen == std::vector<std::string>{"fsync " + tmp, "rename " + tmp + " " + path,
                                         "fsync " + s.dir.string()});
  CHECK(test::slurp(path) == "new\n");
  CHECK_FALSE(fs::exists(tmp));
}

TEST_CASE("atomic file: an npy record file is synced, renamed, its folder synced",
          "[atomic_file][npy]") {
  Scratch s("npy");
  const std::string path = s("a.npy");
  NpyRecordWriter w(path, "|u1", {2, 3});
  const unsigned char row[3] = {1, 2, 3};
  w.write(0, row);
  w.write(1, row);
  start_recording();
  w.commit();
  CHECK(recorded() == std::vector<std::string>{"fsync " + path + ".tmp",
                                               "rename " + path + ".tmp " + path,
                                               "fsync " + s.dir.string()});
  CHECK(read_npy(path).bytes.size() == 6);
}

TEST_CASE("atomic file: a FIFO and a symlink are written through, not renamed over",
          "[atomic_file]") {
  Scratch s("through");
  // a FIFO gets the bytes and stays a FIFO; nothing is renamed or left beside it
  const std::string fifo = s("pipe");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK(is_write_through(fifo));
  FifoReader reader(fifo);
  start_recording();
  write_file_atomic(fifo, "through a pipe\n");
  const std::vector<std::string> seen = recorded();
  CHECK(reader.finish() == "through a pipe\n");
  CHECK(seen.empty());
  CHECK(fs::is_fifo(fs::symlink_status(fifo)));
  CHECK(std::distance(fs::directory_iterator(s.dir), fs::directory_iterator()) == 1);

  // a symlink stays a link; its target holds the new bytes
  test::write_text(s("target.json"), "old old old\n");
  fs::create_symlink(s("target.json"), s("link.json"));
  write_file_atomic(s("link.json"), "new\n");
  CHECK(fs::is_symlink(s("link.json")));
  CHECK(test::slurp(s("target.json")) == "new\n");

  // a missing file and a regular file are renamed into place
  CHECK_FALSE(is_write_through(s("none.json")));
  CHECK_FALSE(is_write_through(s("target.json")));
}

TEST_CASE("bench -o a FIFO or /dev/stdout: the result comes through, the path stays",
          "[atomic_file][cli]") {
  Scratch s("cli");
  const std::string args = "bench --policies scan,dar --occluders 2 --scenes 2 -q -o ";
  REQUIRE(test::run_laxray(s.dir.string(), args + s("plain.json")).code == 0);
  auto without_timing = [](const std::string& text) {
    Json j = parse_json_text(text, "output");
    j.erase("timing");
    return j.dump();
  };
  Json plain = read_json_file(s("plain.json"));
  plain.erase("timing");

  // a FIFO: read by another thread, still a FIFO after
  const std::string fifo = s("pipe");
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  FifoReader reader(fifo);
  REQUIRE(test::run_laxray(s.dir.string(), args + fifo).code == 0);
  CHECK(without_timing(reader.finish()) == plain.dump());
  CHECK(fs::is_fifo(fs::symlink_status(fifo)));

  // /dev/stdout (redirected to a file by run_laxray): the device link is not replaced
  const fs::file_status before = fs::symlink_status("/dev/stdout");
  const test::CliRun r = test::run_laxray(s.dir.string(), args + "/dev/stdout");
  REQUIRE(r.code == 0);
  CHECK(without_timing(r.out) == plain.dump());
  CHECK(fs::symlink_status("/dev/stdout").type() == before.type());
  CHECK_FALSE(fs::exists("/dev/stdout.tmp." + std::to_string(::getpid())));

  // --resume needs a regular file to continue
  const test::CliRun resume = test::run_laxray(s.dir.string(), args + fifo + " --resume");
  CHECK(resume.code == 1);
  CHECK(resume.err.find("is not a regular file") != std::string::npos);
}

TEST_CASE("recorded paths: absolute ones relative to the working directory", "[atomic_file]") {
  const std::string cwd = fs::current_path().string();
  CHECK(recorded_path(cwd + "/data/fcn") == "data/fcn");
  CHECK(recorded_path("data/fcn") == "data/fcn");
  CHECK(recorded_path("../x/./y.json") == "../x/./y.json");
  const std::string outside = recorded_path("/laxray_nowhere/fcn_v2");
  CHECK(outside.front() != '/');
  CHECK(fs::weakly_canonical(fs::path(cwd) / outside) == fs::path("/laxray_nowhere/fcn_v2"));
}
