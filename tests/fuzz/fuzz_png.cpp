// libFuzzer target: the PNG loaders (decode_depth_png, 16-bit millimetre depth; decode_png8 as
// grey and as RGB) on arbitrary bytes. A bad file must be a laxray::Error, never a crash, a
// hang, undefined behaviour or an allocation beyond kMaxPngSide x kMaxPngSide.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "laxray/base/error.hpp"
#include "laxray/io/image_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // A valid image up to kMaxPngSide^2 (8192 x 8192, 16-bit RGBA: 512 MB) is a legitimate input
  // but decodes for seconds under ASan: the fuzzer looks at images of at most 1024 x 1024
  // (IHDR width and height, big-endian at bytes 16 and 20) and ends nothing else early.
  if (size >= 24) {
    auto be32 = [&](size_t at) {
      return (uint32_t(data[at]) << 24) | (uint32_t(data[at + 1]) << 16) |
             (uint32_t(data[at + 2]) << 8) | uint32_t(data[at + 3]);
    };
    if (uint64_t(be32(16)) * be32(20) > 1024u * 1024u) return 0;
  }
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    int w = 0, h = 0;
    const std::vector<float> depth = laxray::decode_depth_png(bytes, "fuzz.png", w, h);
    if (w < 1 || h < 1 || w > laxray::kMaxPngSide || h > laxray::kMaxPngSide ||
        depth.size() != static_cast<size_t>(w) * h)
      std::abort();
  } catch (const laxray::Error&) {
  }
  for (int channels : {1, 3}) {
    try {
      const laxray::Image8 img = laxray::decode_png8(bytes, "fuzz.png", channels);
      if (img.width < 1 || img.height < 1 || img.channels != channels ||
          img.data.size() != static_cast<size_t>(img.width) * img.height * channels)
        std::abort();
    } catch (const laxray::Error&) {
    }
  }
  return 0;
}
