#pragma once
// The success-rate gate (laxray compare, laxray.compare): two bench results of the same task,
// paired rollout by rollout on (policy, occluders, scene seed), tested for a regression with the
// exact McNemar test per policy (the headline) and per cell, Holm-adjusted, with the paired
// difference's interval, an optional non-inferiority margin and the run's power. Report schema:
// bench/BENCH_SCHEMA.md ("laxray compare"); the statistics: bench/paired_stats.hpp.
#include <string>

#include "laxray/io/json_util.hpp"

namespace laxray {

constexpr const char* kCompareFormat = "laxray.compare/1";

struct CompareOptions {
  // the family-wise error rate of the verdicts (Holm over the policies, and separately over the
  // cells); the intervals are two-sided at 1 - alpha
  double alpha = 0.05;
  // non-inferiority margin in points: the gate fails where a policy's drop may exceed it (the
  // upper end of its drop's interval is above it); negative: no margin
  double margin = -1;
  // also fail on a cell that regressed (Holm over every cell compared); by default the cells are
  // reported and only the per-policy pooled tests gate
  bool gate_cells = false;
  // the power the report's detectable drop and scene counts are computed for, and the drop (in
  // points) its scene count is for
  double power = 0.8;
  double planned_drop_points = 5;
};

// Throws laxray::Error (one line, naming the file and the key) unless both inputs are complete,
// unsharded bench results of the same task (generator, seed, scenes, occluders, reveal,
// max_actions) whose rollouts each cover their protocol exactly once. `*_source` name the inputs.
Json compare_bench_results(const Json& baseline, const std::string& baseline_source,
                           const Json& candidate, const std::string& candidate_source,
                           const CompareOptions& options = {});

// the same from two result files (read here, errors naming the file); the same file twice is
// refused
Json compare_bench_files(const std::string& baseline, const std::string& candidate,
                         const CompareOptions& options = {});

// the report as Markdown (a pull request comment or a CI job summary) and as one summary line
std::string compare_markdown(const Json& report);
std::string compare_summary_line(const Json& report);

// the candidate result with an accepted regression recorded under "accepted_regression"
// ({reason, regressed, baseline_version}); throws when `reason` is empty
Json accept_regression(const Json& candidate, const Json& report, const std::string& reason);

}  // namespace laxray
