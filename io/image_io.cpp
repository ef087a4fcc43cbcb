#include "laxray/io/image_io.hpp"

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "laxray/base/error.hpp"
#include "laxray/io/atomic_file.hpp"

#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#define STBI_FAILURE_USERMSG
#include <stb/stb_image.h>

namespace laxray {

namespace {

void put_u32(std::string& s, uint32_t v) {
  const char b[4] = {static_cast<char>(v >> 24), static_cast<char>(v >> 16),
                     static_cast<char>(v >> 8), static_cast<char>(v)};
  s.append(b, 4);
}

// one PNG chunk: length, type, payload, CRC over type + payload
void put_chunk(std::string& png, const char type[4], const std::string& payload) {
  put_u32(png, static_cast<uint32_t>(payload.size()));
  std::string body(type, 4);
  body += payload;
  png += body;
  put_u32(png, static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(body.data()),
                                           static_cast<uInt>(body.size()))));
}

}  // namespace

std::string encode_png(const uint8_t* data, int w, int h, int channels, int bit_depth) {
  if (w <= 0 || h <= 0) throw Error("png: image size must be positive");
  const int color_type = channels == 1 ? 0 : channels == 3 ? 2 : channels == 4 ? 6 : -1;
  if (color_type < 0) throw Error("png: unsupported channel count");
  if (bit_depth != 8 && bit_depth != 16) throw Error("png: bit depth must be 8 or 16");
  const size_t bytes_per_px = static_cast<size_t>(channels) * (bit_depth / 8);
  const size_t row = static_cast<size_t>(w) * bytes_per_px;
  // scanlines, each preceded by filter type 0 (none); 16-bit samples are big-endian
  std::string raw;
  raw.reserve((row + 1) * h);
  for (int y = 0; y < h; ++y) {
    raw.push_back(0);
    raw.append(reinterpret_cast<const char*>(data) + y * row, row);
  }
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::string packed(packed_size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(&packed[0]), &packed_size,
                reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()),
                6) != Z_OK)
    throw Error("png: compression failed");
  packed.resize(packed_size);

  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put_u32(ihdr, static_cast<uint32_t>(w));
  put_u32(ihdr, static_cast<uint32_t>(h));
  ihdr += static_cast<char>(bit_depth);
  ihdr += static_cast<char>(color_type);
  ihdr += std::string(3, '\0');  // compression, filter, interlace
  put_chunk(png, "IHDR", ihdr);
  put_chunk(png, "IDAT", packed);
  put_chunk(png, "IEND", "");
  return png;
}

void write_png8(const std::string& path, const Image8& img) {
  write_file_atomic(path, encode_png(img.data.data(), img.width, img.height, img.channels, 8));
}

void write_png16(const std::string& path, const std::vector<uint16_t>& data, int w, int h) {
  std::vector<uint8_t> be(data.size() * 2);
  for (size_t i = 0; i < data.size(); ++i) {
    be[2 * i] = static_cast<uint8_t>(data[i] >> 8);
    be[2 * i + 1] = static_cast<uint8_t>(data[i] & 0xFF);
  }
  write_file_atomic(path, encode_png(be.data(), w, h, 1, 16));
}

std::vector<uint16_t> depth_to_mm(const std::vector<float>& depth) {
  std::vector<uint16_t> mm(depth.size());
  for (size_t i = 0; i < depth.size(); ++i) {
    const double v = std::lround(static_cast<double>(depth[i]) * 1000.0);
    if (!(v >= 0) || v > 65535)
      throw Error("depth image: value out of the 16-bit millimetre range");
    mm[i] = static_cast<uint16_t>(v);
  }
  return mm;
}

void write_depth_png(const std::string& path, const std::vector<float>& depth, int w, int h) {
  write_png16(path, depth_to_mm(depth), w, h);
}

namespace {

std::string read_bytes(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open " + what);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

// the PNG's header, checked (size within kMaxPngSide) before any pixel is decoded; returns the
// bytes for stb_image, without empty IDAT chunks (legal, but an empty first IDAT makes stb_image
// memcpy to a null pointer: undefined behaviour, found by tests/fuzz/fuzz_png)
std::string checked_png(const std::string& bytes, const std::string& source, const char* what) {
  const auto* p = reinterpret_cast<const stbi_uc*>(bytes.data());
  int w = 0, h = 0, c = 0;
  if (bytes.size() > (1u << 30) ||
      !stbi_info_from_memory(p, static_cast<int>(bytes.size()), &w, &h, &c))
    throw Error(source + ": cannot read " + what + " (" +
                (bytes.size() > (1u << 30) ? "file too large" : stbi_failure_reason()) + ")");
  if (w > kMaxPngSide || h > kMaxPngSide)
    throw Error(source + ": " + what + " is " + std::to_string(w) + "x" + std::to_string(h) +
                " pixels, more than " + std::to_string(kMaxPngSide) + " on a side");
  // every chunk (length, type, data, CRC) must lie inside the file up to IEND: stb_image
  // reallocates its buffer to a chunk's stated length before reading it, so a 1 kB file
  // claiming a 1 GB IDAT would cost a 2 GB allocation (found by tests/fuzz/fuzz_png)
  std::string png = bytes.substr(0, 8);
  size_t at = 8;
  while (at < bytes.size()) {
    if (bytes.size() - at < 12)  // stb_image would read the missing length as a huge one
      throw Error(source + ": cannot read " + what + " (truncated chunk at byte " +
                  std::to_string(at) + " of " + std::to_string(bytes.size()) + ")");
    const size_t length = (size_t(p[at]) << 24) | (size_t(p[at + 1]) << 16) |
                          (size_t(p[at + 2]) << 8) | size_t(p[at + 3]);
    if (length > bytes.size() - at - 12)
      throw Error(source + ": cannot read " + what + " (truncated: a " + std::to_string(length) +
                  "-byte chunk in a " + std::to_string(bytes.size()) + "-byte file)");
    const bool iend = std::memcmp(&p[at + 4], "IEND", 4) == 0;
    if (length > 0 || std::memcmp(&p[at + 4], "IDAT", 4) != 0) png.append(bytes, at, 12 + length);
    at += 12 + length;
    if (iend) break;
  }
  if (at < bytes.size()) png.append(bytes, at, std::string::npos);
  return png;
}

}  // namespace

std::vector<float> decode_depth_png(const std::string& bytes, const std::string& source, int& w,
                                    int& h) {
  const std::string png = checked_png(bytes, source, "depth PNG");
  const auto* p = reinterpret_cast<const stbi_uc*>(png.data());
  const int len = static_cast<int>(png.size());
  if (!stbi_is_16_bit_from_memory(p, len))
    throw Error(source + ": depth PNG must be 16-bit millimetres (found 8-bit)");
  int channels = 0;
  stbi_us* px = stbi_load_16_from_memory(p, len, &w, &h, &channels, 1);
  if (!px) throw Error(source + ": cannot read depth PNG (" + stbi_failure_reason() + ")");
  std::vector<float> depth(static_cast<size_t>(w) * h);
  for (size_t i = 0; i < depth.size(); ++i) depth[i] = static_cast<float>(px[i]) / 1000.0f;
  stbi_image_free(px);
  return depth;
}

std::vector<float> read_depth_png(const std::string& path, int& w, int& h) {
  return decode_depth_png(read_bytes(path, "depth PNG"), path, w, h);
}

Image8 decode_png8(const std::string& bytes, const std::string& source, int channels) {
  if (channels < 1 || channels > 4) throw Error(source + ": PNG channel count must be 1 to 4");
  const std::string png = checked_png(bytes, source, "PNG");
  const auto* p = reinterpret_cast<const stbi_uc*>(png.data());
  Image8 img;
  int file_channels = 0;
  stbi_uc* px = stbi_load_from_memory(p, static_cast<int>(png.size()), &img.width, &img.height,
                                      &file_channels, channels);
  if (!px) throw Error(source + ": cannot read PNG (" + stbi_failure_reason() + ")");
  img.channels = channels;
  img.data.assign(px, px + static_cast<size_t>(img.width) * img.height * channels);
  stbi_image_free(px);
  return img;
}

Image8 read_png8(const std::string& path, int channels) {
  return decode_png8(read_bytes(path, "PNG"), path, channels);
}

}  // namespace laxray
