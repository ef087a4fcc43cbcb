#include "laxray/bench/bench_api.hpp"

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_result.hpp"

namespace laxray {

namespace {

BenchRunOptions run_options(int threads) {
  if (threads < 0) throw Error("bench: threads must be >= 0 (0: the OpenMP default)");
  BenchRunOptions o;
  o.threads = threads;
  return o;
}

}  // namespace

std::string run_bench_to_files(BenchConfig config, int threads, const std::string& json_out,
                               const std::string& markdown_out) {
  finalize_bench_config(config);
  // the output paths are checked before the run, so a bad one costs no rollouts
  if (!json_out.empty()) check_output_path(json_out, "json_out");
  if (!markdown_out.empty()) check_output_path(markdown_out, "markdown_out");
  const BenchRunOptions options = run_options(threads);
  return write_bench_files(bench_result_json(run_bench(config, options)), json_out, markdown_out);
}

std::string run_bench_json(BenchConfig config, int threads) {
  finalize_bench_config(config);
  const BenchRunOptions options = run_options(threads);
  return bench_result_json(run_bench(config, options)).dump(2) + "\n";
}

}  // namespace laxray
