#pragma once
// Where a result was made: the context Google Benchmark records beside its numbers (host, CPU,
// compiler, build type, library versions, threads, date), written by `bench` into every result
// file's "timing" (which no comparison reads), and kept per shard by `merge`.
#include "laxray/io/json_util.hpp"

namespace laxray {

// the machine context of a run on `threads` threads, as a JSON object: host_name, cpu_model,
// num_cpus, cpu_simd (the SIMD extensions the CPU has, of those the libraries dispatch on),
// embree_isa, opencv_cpu_disable, fcn_cpu_dispatch and glibc_tunables (the dispatch settings in
// force), compiler, build_type, laxray, embree, opencv and glibc versions, threads, date (UTC,
// ISO 8601)
Json machine_context(int threads);

// one line naming the machine of a context: "AMD EPYC, 2 CPUs (sse4.2 avx avx2 fma), gcc 12.2.0,
// Release"; "unknown machine" when the context is not an object
std::string machine_line(const Json& context);

}  // namespace laxray
