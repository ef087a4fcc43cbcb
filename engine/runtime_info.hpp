#pragma once
// What the engine runs on, for a result file's machine context (bench/machine_context.hpp):
// the Embree library and the kernels it was told to dispatch to.
#include <string>

namespace laxray {

// Embree's version as its library reports it, e.g. "3.13.5"
std::string embree_version();
// the ISA whose kernels Embree was told to use (LAXRAY_EMBREE_ISA), or "auto": the best the CPU
// supports. Results do not depend on it (docs/determinism.md); the determinism test checks that.
std::string embree_isa();

}  // namespace laxray
