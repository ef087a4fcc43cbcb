#pragma once
// Bench result files: the result JSON of a run (schema: bench/BENCH_SCHEMA.md), reading a
// result back, merging shard results, and writing the JSON and Markdown atomically.
#include <string>
#include <vector>

#include "laxray/bench/bench.hpp"

namespace laxray {

// the result file: format, complete, config, cells, average, paired, rollouts, timing
Json bench_result_json(const BenchConfig& config, const std::vector<RolloutRecord>& rollouts,
                       const Json& timing, bool complete = true);
Json bench_result_json(const BenchResult& result);

// the configuration a result file was written with (finalized), and its rollouts
BenchConfig bench_config_from_result(const Json& result, const std::string& source);
std::vector<RolloutRecord> bench_rollouts_from_result(const Json& result,
                                                      const std::string& source);

// Merge shard results: configurations must agree apart from the shard; together the rollouts
// must cover the unsharded protocol exactly once. The result equals the unsharded run's apart
// from timing. `sources` name the inputs in errors.
Json merge_bench_results(const std::vector<Json>& parts, const std::vector<std::string>& sources);

// Throws unless `path` can be written: its folder exists and is writable and it is not a folder
// (checked before a long run, so a bad path fails at once and leaves no file). `option` names
// the flag in the error.
void check_output_path(const std::string& path, const std::string& option);
// write the result JSON (`out`) and the Markdown report (`markdown`), atomically; empty paths
// are skipped. Returns the Markdown.
std::string write_bench_files(const Json& result, const std::string& out,
                              const std::string& markdown);

}  // namespace laxray
