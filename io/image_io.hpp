#pragma once
// PNG files. Writing is our own small encoder over zlib (8-bit grey, 8-bit RGB, 16-bit grey);
// reading uses stb_image. Depth PNGs are 16-bit millimetres with 0 = missing (RGB-D convention).
#include <cstdint>
#include <string>
#include <vector>

namespace laxray {

struct Image8 {
  int width = 0, height = 0, channels = 1;
  std::vector<uint8_t> data;  // (height x width x channels)
};

std::string encode_png(const uint8_t* data, int width, int height, int channels, int bit_depth);
void write_png8(const std::string& path, const Image8& image);
void write_png16(const std::string& path, const std::vector<uint16_t>& data, int width, int height);

// depth (m, 0 = none) <-> 16-bit millimetres; depth beyond 65.535 m is an error
std::vector<uint16_t> depth_to_mm(const std::vector<float>& depth_m);
void write_depth_png(const std::string& path, const std::vector<float>& depth_m, int width,
                     int height);

// read a 16-bit (or 8-bit) single-channel PNG as depth in metres; errors name the file
std::vector<float> read_depth_png(const std::string& path, int& width, int& height);
// read any PNG as 8-bit with the given channel count (1 or 3)
Image8 read_png8(const std::string& path, int channels);
// the same two from a PNG file's bytes held in memory; errors name `source`. Both refuse an
// image wider or taller than kMaxPngSide before decoding it.
constexpr int kMaxPngSide = 8192;
std::vector<float> decode_depth_png(const std::string& bytes, const std::string& source, int& width,
                                    int& height);
Image8 decode_png8(const std::string& bytes, const std::string& source, int channels);

}  // namespace laxray
