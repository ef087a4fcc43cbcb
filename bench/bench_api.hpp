#pragma once
// The bench for outside projects (installed, no third-party types): run a configuration with
// every policy known to make_policy (built-in or registered) and write its result files, as
// `laxray bench` does. The JSON itself stays inside the library (bench/bench_result.hpp).
#include <string>

#include "laxray/bench/bench_config.hpp"

namespace laxray {

// Runs `config` (finalize_bench_config is applied) on `threads` threads (0: the OpenMP default)
// and writes the result JSON to `json_out` and the Markdown table to `markdown_out` (either
// empty: not written; both checked before anything runs). Returns the Markdown table.
// Throws laxray::Error naming the bad field, file or rollout.
std::string run_bench_to_files(BenchConfig config, int threads, const std::string& json_out,
                               const std::string& markdown_out = "");

// The same run's result JSON as text (the bytes of the result file json_out would hold).
std::string run_bench_json(BenchConfig config, int threads = 0);

}  // namespace laxray
