// libFuzzer target: the .npy reader (read_npy_bytes = read_npy's parser) on arbitrary bytes. A
// bad file must be a laxray::Error, never a crash, a hang, undefined behaviour or an allocation
// larger than the file; an accepted array holds exactly count() elements of its dtype.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "laxray/base/error.hpp"
#include "laxray/io/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const laxray::NpyArray a = laxray::read_npy_bytes(bytes, "fuzz.npy");
    if (a.bytes.size() > size) std::abort();
    if (a.count() > 0 && a.bytes.size() % static_cast<size_t>(a.count()) != 0) std::abort();
  } catch (const laxray::Error&) {
  }
  return 0;
}
