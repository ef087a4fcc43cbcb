// .npy files: what numpy writes is what read_npy reads, and broken files are named errors.
#include <catch2/catch.hpp>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "laxray/base/error.hpp"
#include "laxray/io/npy.hpp"

using namespace laxray;

namespace {

std::string temp_path(const char* name) {
  return std::string("/tmp/laxray_npy_") + name;
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

}  // namespace

TEST_CASE("npy header follows numpy's format 1.0 layout", "[npy]") {
  const std::string h = npy_header("<f4", {3, 4});
  CHECK(h.size() % 64 == 0);
  CHECK(h.compare(0, 6, "\x93NUMPY") == 0);
  CHECK(h[6] == 1);
  CHECK(h[7] == 0);
  CHECK(h.back() == '\n');
  CHECK(h.find("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }") == 10);
  // a one-dimensional shape keeps numpy's trailing comma
  CHECK(npy_header("|u1", {5}).find("'shape': (5,)") != std::string::npos);
}

TEST_CASE("npy round trip through the atomic writer and the record writer", "[npy]") {
  const std::string a = temp_path("whole.npy");
  const float values[6] = {0.5f, -1, 2, 3.25f, 4, 1e-3f};
  write_npy_atomic(a, "<f4", {2, 3}, values, sizeof values);
  const NpyArray back = read_npy(a);
  CHECK(back.dtype == "<f4");
  CHECK(back.shape == std::vector<int64_t>{2, 3});
  REQUIRE(back.bytes.size() == sizeof values);
  CHECK(std::memcmp(back.bytes.data(), values, sizeof values) == 0);

  // records written out of order land at their index
  const std::string b = temp_path("records.npy");
  {
    NpyRecordWriter w(b, "<u2", {3, 2});
    const uint16_t r2[2] = {5, 6}, r0[2] = {1, 2}, r1[2] = {3, 4};
    w.write(2, r2);
    w.write(0, r0);
    w.write(1, r1);
    CHECK_THROWS_AS(w.write(3, r0), Error);
    w.commit();
  }
  const NpyArray rec = read_npy(b);
  const uint16_t* p = reinterpret_cast<const uint16_t*>(rec.bytes.data());
  CHECK(std::vector<uint16_t>(p, p + 6) == std::vector<uint16_t>{1, 2, 3, 4, 5, 6});
  std::remove(a.c_str());
  std::remove(b.c_str());
}

TEST_CASE("an uncommitted record file leaves nothing behind", "[npy]") {
  const std::string path = temp_path("abandoned.npy");
  std::remove(path.c_str());
  { NpyRecordWriter w(path, "|u1", {4, 4}); }
  CHECK_FALSE(std::ifstream(path).good());
  CHECK_FALSE(std::ifstream(path + ".tmp").good());
}

TEST_CASE("broken npy files are errors naming the file", "[npy]") {
  const std::string path = temp_path("bad.npy");
  auto fails_with = [&](const std::string& bytes, const std::string& part) {
    write_bytes(path, bytes);
    CHECK_THROWS_WITH(read_npy(path), Catch::Contains(path) && Catch::Contains(part));
  };
  fails_with("not numpy at all", "bad magic");
  const std::string good = npy_header("<f4", {2, 2});
  fails_with(good + std::string(8, '\0'), "shorter than its shape");
  fails_with(good.substr(0, 20), "truncated npy header");
  std::string fortran = npy_header("<f4", {1});
  fortran.replace(fortran.find("False"), 5, "True ");
  fails_with(fortran + std::string(4, '\0'), "Fortran");
  std::string object = npy_header("|O", {1});
  fails_with(object + std::string(8, '\0'), "unsupported npy dtype");
  CHECK_THROWS_WITH(read_npy(temp_path("missing.npy")), Catch::Contains("cannot open"));
  std::remove(path.c_str());
}
