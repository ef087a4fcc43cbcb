// Bad inputs (README "Bad input" table) not covered elsewhere, with the exact exit status 1 and
// message: huge and zero image sizes, unwritable output folders of occupancy / rollout / merge,
// every malformed --shard and scenario-file shard. Also the in-memory loaders the fuzz targets
// use (tests/fuzz), their regression inputs, and a replay of every seed corpus file.
#include <stdlib.h>
#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/io/image_io.hpp"
#include "laxray/io/json_util.hpp"
#include "laxray/io/npy.hpp"
#include "laxray/io/scene_io.hpp"
#include "tests/file_helpers.hpp"

using namespace laxray;
namespace fs = std::filesystem;

using test::slurp;

namespace {

struct Dir {
  std::string path;
  Dir() {
    char name[] = "/tmp/laxray_bad_XXXXXX";
    REQUIRE(::mkdtemp(name) != nullptr);
    path = name;
  }
  ~Dir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator()(const std::string& name) const { return path + "/" + name; }
};

void write_bytes(const std::string& path, const std::string& bytes) {
  test::write_text(path, bytes);
}

using Cli = test::CliRun;

Cli run_cli(const Dir& dir, const std::string& args) {
  return test::run_laxray(dir.path, args);
}

// exit status 1 and exactly the one line "laxray: error: <message>"
void check_error(const Cli& r, const std::string& message) {
  INFO("stderr: " << r.err);
  CHECK(r.code == 1);
  CHECK(r.err == "laxray: error: " + message + "\n");
}

// the 3-object scene of test_cli_errors.cpp
Json small_scene() {
  return test::three_object_scene();
}

std::string npy_file(const std::string& dtype, const std::string& shape, const std::string& data) {
  std::string dict = "{'descr': '" + dtype + "', 'fortran_order': False, 'shape': " + shape + ", }";
  dict.append((64 - (10 + dict.size() + 1) % 64) % 64, ' ');
  dict.push_back('\n');
  std::string out("\x93NUMPY\x01\x00", 8);
  out.push_back(static_cast<char>(dict.size() & 0xff));
  out.push_back(static_cast<char>(dict.size() >> 8));
  return out + dict + data;
}

std::vector<std::string> corpus(const std::string& target) {
  std::vector<std::string> files;
  for (const auto& e :
       fs::directory_iterator(std::string(LAXRAY_SOURCE_DIR) + "/tests/fuzz/corpus/" + target))
    files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST_CASE("bad input: zero and huge image sizes, exit 1, nothing written", "[cli][bad_input]") {
  Dir dir;
  const std::string out = dir("out");
  for (const auto& [w, h] : {std::pair{8193, 256}, std::pair{256, 100000}, std::pair{0, 256},
                             std::pair{256, -1}, std::pair{1000000000, 1000000000}}) {
    INFO(w << " x " << h);
    Json j = small_scene();
    j["camera"]["width"] = w;
    j["camera"]["height"] = h;
    write_bytes(dir("s.json"), j.dump());
    const std::string msg =
        dir("s.json") + ": camera.width and camera.height must be in [1, 8192] pixels";
    check_error(run_cli(dir, "render '" + dir("s.json") + "' --out '" + out + "'"), msg);
    check_error(run_cli(dir, "occupancy '" + dir("s.json") + "' --out '" + out + "'"), msg);
    check_error(run_cli(dir, "rollout '" + dir("s.json") + "' --policy dar --out '" + out + "'"),
                msg);
    CHECK_FALSE(fs::exists(out));
  }
  // a camera too large for an int is out of range already as a number
  Json j = small_scene();
  j["camera"]["width"] = int64_t(1) << 40;
  write_bytes(dir("s.json"), j.dump());
  check_error(run_cli(dir, "render '" + dir("s.json") + "' --out '" + out + "'"),
              dir("s.json") + ".camera.width is out of range");
  CHECK_FALSE(fs::exists(out));
}

// root ignores permissions, so "unwritable" is a path below a regular file
TEST_CASE("bad input: unwritable output of occupancy, rollout and merge", "[cli][bad_input]") {
  Dir dir;
  write_bytes(dir("s.json"), small_scene().dump());
  write_bytes(dir("plain"), "x");
  const std::string below = dir("plain") + "/out";
  check_error(run_cli(dir, "occupancy '" + dir("s.json") + "' --out '" + below + "'"),
              below + ": cannot create output folder");
  check_error(run_cli(dir, "rollout '" + dir("s.json") + "' --policy dar --out '" + below + "'"),
              below + ": cannot create output folder");
  // merge checks -o before reading its inputs
  const Cli merge = run_cli(dir, "merge '" + dir("s.json") + "' -o '" + below + "/m.json'");
  CHECK(merge.code == 1);
  CHECK_THAT(merge.err, Catch::StartsWith("laxray: error: ") && Catch::Contains(below));
  CHECK(slurp(dir("plain")) == "x");
  for (const auto& e : fs::recursive_directory_iterator(dir.path))
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
}

TEST_CASE("bad input: every malformed --shard, exit 1 and the same message", "[cli][bad_input]") {
  Dir dir;
  const std::string base =
      "bench --policies scan --occluders 2 --scenes 1 -q -o '" + dir("o.json") + "' --shard ";
  for (const char* shard : {"3/2", "2/2", "1", "a/b", "-1/2", "1/0", "0/0", "0/2/3", "", "/", "0/",
                            "/2", " 0/2", "0/2 ", "+0/2", "0x1/2", "0/1234567", "1.5/4"}) {
    INFO("--shard '" << shard << "'");
    check_error(
        run_cli(dir, base + "'" + shard + "'"),
        std::string("--shard \"") + shard + "\": expected i/n with 0 <= i < n (0-based), e.g. 0/4");
  }
  // the same in a scenario file, as a string or as {index, count}
  const std::string cfg = dir("c.json");
  const std::string run = "bench --policies scan --occluders 2 --scenes 1 -q -o '" + dir("o.json") +
                          "' --config '" + cfg + "'";
  write_bytes(cfg, R"({"shard": "3/2"})");
  check_error(run_cli(dir, run),
              "--shard \"3/2\": expected i/n with 0 <= i < n (0-based), e.g. 0/4");
  write_bytes(cfg, R"({"shard": {"index": 0, "count": 0}})");
  check_error(run_cli(dir, run), "bench: shard 0/0 must satisfy 0 <= i < n");
  write_bytes(cfg, R"({"shard": {"index": -1, "count": 2}})");
  check_error(run_cli(dir, run), "bench: shard -1/2 must satisfy 0 <= i < n");
  write_bytes(cfg, R"({"shard": 5})");
  check_error(run_cli(dir, run), cfg + ".shard must be a JSON object");
  CHECK_FALSE(fs::exists(dir("o.json")));
}

// --- the in-memory loaders of the fuzz targets --------------------------------------------

TEST_CASE("loaders: read_scene_text is read_scene_file on the file's bytes", "[bad_input]") {
  Dir dir;
  const std::string text = small_scene().dump(1);
  write_bytes(dir("s.json"), text);
  CHECK(read_scene_text(text, "mem").state == read_scene_file(dir("s.json")).state);
  CHECK_THROWS_WITH(read_scene_text(text.substr(0, 40), "mem.json"),
                    Catch::StartsWith("mem.json: malformed JSON at byte"));
  CHECK_THROWS_WITH(read_scene_text("{\"format\": 1e400}", "mem.json"),
                    Catch::StartsWith("mem.json: unreadable JSON"));
  CHECK_THROWS_WITH(read_scene_text("[]"), Catch::StartsWith("scene: "));
}

TEST_CASE("loaders: PNGs from memory, and refused above kMaxPngSide before decoding", "[bad_input]") {
  Dir dir;
  const std::vector<float> depth{0.0f, 0.5f, 1.25f, 65.535f, 0.001f, 2.0f};
  write_depth_png(dir("d.png"), depth, 3, 2);
  int w = 0, h = 0;
  CHECK(decode_depth_png(slurp(dir("d.png")), "mem", w, h) == read_depth_png(dir("d.png"), w, h));
  CHECK(w == 3);
  CHECK(h == 2);
  const Image8 grey{2, 1, 1, {7, 200}};
  write_png8(dir("g.png"), grey);
  CHECK(decode_png8(slurp(dir("g.png")), "mem", 1).data == grey.data);
  CHECK_THROWS_WITH(decode_depth_png(slurp(dir("g.png")), "g.png", w, h),
                    "g.png: depth PNG must be 16-bit millimetres (found 8-bit)");
  CHECK_THROWS_WITH(decode_png8(slurp(dir("g.png")), "g.png", 0),
                    "g.png: PNG channel count must be 1 to 4");
  CHECK_THROWS_WITH(read_depth_png(dir("none.png"), w, h),
                    dir("none.png") + ": cannot open depth PNG");
  CHECK_THROWS_WITH(decode_png8("", "e.png", 1), Catch::StartsWith("e.png: cannot read PNG ("));
  CHECK_THROWS_WITH(decode_png8(slurp(dir("g.png")).substr(0, 40), "cut.png", 3),
                    Catch::StartsWith("cut.png: cannot read PNG ("));
  // a real 8193 x 1 image, and a header claiming 9000 x 9000 (nothing behind it)
  const std::vector<uint8_t> row(8193, 9);
  const std::string wide = encode_png(row.data(), 8193, 1, 1, 8);
  CHECK_THROWS_WITH(decode_png8(wide, "wide.png", 1),
                    "wide.png: PNG is 8193x1 pixels, more than 8192 on a side");
  std::string claim = encode_png(row.data(), 1, 1, 1, 16);
  const unsigned char big[8] = {0, 0, 0x23, 0x28, 0, 0, 0x23, 0x28};  // 9000, 9000
  std::memcpy(&claim[16], big, 8);
  CHECK_THROWS_WITH(decode_depth_png(claim, "claim.png", w, h),
                    "claim.png: depth PNG is 9000x9000 pixels, more than 8192 on a side");
}

// found by fuzz_png (tests/fuzz/corpus/fuzz_png/idat_claims_1GB.png): a 931-byte PNG whose IDAT
// chunk claims 1124074346 bytes made stb_image reallocate 2 GB before it noticed the end
TEST_CASE("loaders: a PNG chunk longer than the file is refused before decoding", "[bad_input]") {
  const std::string file =
      slurp(std::string(LAXRAY_SOURCE_DIR) + "/tests/fuzz/corpus/fuzz_png/idat_claims_1GB.png");
  REQUIRE(file.size() == 931);
  CHECK_THROWS_WITH(decode_png8(file, "x.png", 3),
                    "x.png: cannot read PNG (truncated: a 1124074346-byte chunk in a 931-byte "
                    "file)");
  int w = 0, h = 0;
  CHECK_THROWS_WITH(decode_depth_png(file, "x.png", w, h),
                    Catch::StartsWith("x.png: cannot read depth PNG (truncated: a 1124074346"));
  // a good file cut anywhere is refused too (a cut chunk header was the slow input
  // cut_chunk_header.png: stb_image read the missing length as 1 GB)
  const std::vector<uint16_t> px{1, 2, 3, 4};
  std::string be;
  for (uint16_t v : px) be += {char(v >> 8), char(v & 0xff)};
  const std::string good = encode_png(reinterpret_cast<const uint8_t*>(be.data()), 2, 2, 1, 16);
  CHECK(decode_depth_png(good, "g", w, h).size() == 4);
  const std::string cut =
      slurp(std::string(LAXRAY_SOURCE_DIR) + "/tests/fuzz/corpus/fuzz_png/cut_chunk_header.png");
  REQUIRE(cut.size() == 43);
  CHECK_THROWS_WITH(decode_png8(cut, "c.png", 1),
                    "c.png: cannot read PNG (truncated chunk at byte 33 of 43)");
  for (size_t cut = 0; cut < good.size(); ++cut)
    CHECK_THROWS_AS(decode_depth_png(good.substr(0, cut), "g", w, h), Error);
}

// found by fuzz_png (tests/fuzz/corpus/fuzz_png/empty_first_idat.png): an empty IDAT chunk before
// any data made stb_image memcpy 0 bytes to a null pointer (UBSan: undefined behaviour). Empty
// IDAT chunks are legal: they are dropped, and the file decodes as without them.
TEST_CASE("loaders: empty IDAT chunks are legal and skipped", "[bad_input]") {
  const std::string file =
      slurp(std::string(LAXRAY_SOURCE_DIR) + "/tests/fuzz/corpus/fuzz_png/empty_first_idat.png");
  int w = 0, h = 0;
  CHECK_THROWS_WITH(decode_depth_png(file, "e.png", w, h),
                    Catch::StartsWith("e.png: cannot read depth PNG ("));
  const std::vector<uint8_t> px{0, 1, 0, 2, 0, 3, 1, 4};  // 2 x 2, 16-bit big-endian
  const std::string good = encode_png(px.data(), 2, 2, 1, 16);
  const std::string empty_idat("\0\0\0\0IDAT\x35\xaf\x06\x1e", 12);  // CRC of "IDAT"
  std::string padded = good;
  padded.insert(33, empty_idat);                  // after the signature and IHDR
  padded.insert(padded.size() - 12, empty_idat);  // and before IEND
  const std::vector<float> want = decode_depth_png(good, "good", w, h);
  CHECK(want == std::vector<float>{0.001f, 0.002f, 0.003f, 0.26f});
  CHECK(decode_depth_png(padded, "padded", w, h) == want);
  CHECK(decode_png8(padded, "padded", 1).data == decode_png8(good, "good", 1).data);
}

// regression inputs found by fuzz_npy (also in tests/fuzz/corpus/fuzz_npy/): a shape whose
// element count overflows int64 (undefined behaviour), and one that asks for 512 GiB from a
// 128-byte file (allocated before the size was checked)
TEST_CASE("loaders: npy shapes that overflow or exceed the file", "[bad_input]") {
  CHECK_THROWS_WITH(read_npy_bytes(npy_file("<f4", "(4294967296, 4294967296, 16)", ""), "o.npy"),
                    "o.npy: npy shape too large");
  CHECK_THROWS_WITH(read_npy_bytes(npy_file("|u1", "(549755813888,)", ""), "b.npy"),
                    "b.npy: npy data shorter than its shape");
  CHECK_THROWS_WITH(read_npy_bytes(npy_file("<u2", "(2, 3)", std::string(11, 'x')), "s.npy"),
                    "s.npy: npy data shorter than its shape");
  CHECK_THROWS_WITH(read_npy_bytes(npy_file("<u2", "(99999999999999999999999,)", ""), "d.npy"),
                    "d.npy: npy shape too large");
  CHECK_THROWS_WITH(read_npy_bytes("\x93NUMPY", "t.npy"), "t.npy: not an npy file (bad magic)");
  // a zero-sized dimension is fine whatever follows it
  const NpyArray empty = read_npy_bytes(npy_file("<f8", "(0, 4294967296, 4294967296)", ""), "z");
  CHECK(empty.bytes.empty());
  // the bytes path and the file path agree
  Dir dir;
  const std::string f4 = npy_file("<f4", "(2,)", std::string("\0\0\0?\0\0\x80?", 8));
  write_bytes(dir("a.npy"), f4);
  const NpyArray a = read_npy(dir("a.npy")), b = read_npy_bytes(f4, "mem");
  CHECK(a.dtype == "<f4");
  CHECK(a.shape == std::vector<int64_t>{2});
  CHECK(a.bytes == b.bytes);
  CHECK(b.bytes.size() == 8);
}

// every seed and regression input of tests/fuzz/corpus: accepted, or a laxray::Error
TEST_CASE("loaders: the fuzz corpora load or fail cleanly", "[bad_input]") {
  size_t n = 0;
  for (const std::string& f : corpus("fuzz_scene")) {
    INFO(f);
    Scene s;
    try {
      s = read_scene_text(slurp(f), f);
    } catch (const Error&) {
    }
    if (s.model.object_count() > 0)
      CHECK(read_scene_text(scene_to_json(s).dump(1), f).state == s.state);
    ++n;
  }
  for (const std::string& f : corpus("fuzz_png")) {
    INFO(f);
    int w = 0, h = 0;
    std::vector<float> depth;
    try {
      depth = decode_depth_png(slurp(f), f, w, h);
    } catch (const Error&) {
    }
    CHECK(depth.size() == static_cast<size_t>(w) * h);
    Image8 img;
    try {
      img = decode_png8(slurp(f), f, 3);
    } catch (const Error&) {
    }
    CHECK(img.data.size() == static_cast<size_t>(img.width) * img.height * img.channels);
    ++n;
  }
  for (const std::string& f : corpus("fuzz_npy")) {
    INFO(f);
    NpyArray a;
    try {
      a = read_npy_bytes(slurp(f), f);
    } catch (const Error&) {
    }
    CHECK(a.bytes.size() <= fs::file_size(f));
    ++n;
  }
  CHECK(n >= 9);
  // the seeds themselves are valid files
  CHECK(read_scene_text(slurp(corpus("fuzz_scene")[0]), "seed").model.object_count() == 3);
}
