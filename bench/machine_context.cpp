#include "laxray/bench/machine_context.hpp"

#include <gnu/libc-version.h>
#include <unistd.h>

#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>

#include "laxray/engine/runtime_info.hpp"
#include "laxray/perception/fcn_perception.hpp"

namespace laxray {

namespace {

// /proc/cpuinfo's first "model name" (x86 Linux), else "unknown"
std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) break;
    const size_t start = line.find_first_not_of(" \t", colon + 1);
    return start == std::string::npos ? "unknown" : line.substr(start);
  }
  return "unknown";
}

// the SIMD extensions Embree, OpenCV and glibc's libm dispatch on, of those the CPU has
std::string cpu_simd() {
  std::string out;
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  const auto add = [&](bool has, const char* name) {
    if (!has) return;
    if (!out.empty()) out += ' ';
    out += name;
  };
  add(__builtin_cpu_supports("sse4.2"), "sse4.2");
  add(__builtin_cpu_supports("avx"), "avx");
  add(__builtin_cpu_supports("avx2"), "avx2");
  add(__builtin_cpu_supports("fma"), "fma");
  add(__builtin_cpu_supports("avx512f"), "avx512f");
  add(__builtin_cpu_supports("avx512bw"), "avx512bw");
  add(__builtin_cpu_supports("avx512vl"), "avx512vl");
#endif
  return out;
}

std::string compiler() {
#if defined(__clang__)
  return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("gcc ") + __VERSION__;
#else
  return "unknown";
#endif
}

std::string env_or_empty(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

Json machine_context(int threads) {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0) host[0] = 0;
  return Json{{"host_name", host},
              {"cpu_model", cpu_model()},
              {"num_cpus", std::thread::hardware_concurrency()},
              {"cpu_simd", cpu_simd()},
              {"embree_isa", embree_isa()},
              {"opencv_cpu_disable", env_or_empty("OPENCV_CPU_DISABLE")},
              {"fcn_cpu_dispatch", fcn_cpu_dispatch()},
              {"glibc_tunables", env_or_empty("GLIBC_TUNABLES")},
              {"compiler", compiler()},
              {"build_type", LAXRAY_BUILD_TYPE},
              {"laxray", LAXRAY_VERSION},
              {"embree", embree_version()},
              {"opencv", opencv_version()},
              {"glibc", gnu_get_libc_version()},
              {"threads", threads},
              {"date", utc_now()}};
}

std::string machine_line(const Json& c) {
  if (!c.is_object()) return "unknown machine";
  const auto text = [&](const char* key) {
    const auto it = c.find(key);
    return it != c.end() && it->is_string() ? it->get<std::string>() : std::string("?");
  };
  const auto it = c.find("num_cpus");
  const std::string cpus =
      it != c.end() && it->is_number_integer() ? std::to_string(it->get<long>()) : "?";
  return text("cpu_model") + ", " + cpus + " CPUs (" + text("cpu_simd") + "), " + text("compiler") +
         ", " + text("build_type");
}

}  // namespace laxray
