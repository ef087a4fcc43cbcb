#include "laxray/engine/runtime_info.hpp"

#include <cstdlib>

#include "laxray/engine/embree_detail.hpp"

namespace laxray {

std::string embree_version() {
  const long v =
      static_cast<long>(rtcGetDeviceProperty(embree_device(), RTC_DEVICE_PROPERTY_VERSION));
  // MAJOR * 10000 + MINOR * 100 + PATCH
  return std::to_string(v / 10000) + "." + std::to_string(v / 100 % 100) + "." +
         std::to_string(v % 100);
}

std::string embree_isa() {
  const char* isa = std::getenv("LAXRAY_EMBREE_ISA");
  return isa && *isa ? isa : "auto";
}

}  // namespace laxray
