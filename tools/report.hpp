#pragma once
// `laxray report`: a static HTML rollout browser over a bench result (opens from disk, no
// server). Every rollout of the result is re-run from its seed through the bench's own code
// path (run_bench_rollout) with its frames kept; the re-run's trace hash must equal the file's
// (else the file came from another build or configuration). Each rollout becomes one image,
// its filmstrip (paper Fig. 6: colour image with blade and push arrow, depth image, P_t /
// P'_{t-1} / P'_t), and one entry of data.js, which the page (tools/report_assets/) reads.
#include <functional>
#include <string>

#include "laxray/bench/bench.hpp"
#include "laxray/io/json_util.hpp"

namespace laxray {

constexpr const char* kReportFormat = "laxray.report/1";
constexpr int kReportFrameGap = 4;  // pixels between the filmstrip's columns

struct ReportOptions {
  int threads = 0;  // 0: the OpenMP default
  // progress lines (done/total, ETA) at most every progress_interval seconds; null: quiet
  std::function<void(const std::string&)> progress;
  double progress_interval = 2.0;
};

struct ReportSummary {
  long rollouts = 0, frames = 0;
  double seconds = 0;   // wall time
  uintmax_t bytes = 0;  // size of the written folder
};

// The page's entry for one re-run rollout: the record's fields, its image, and one frame per
// decision (push or no_action) plus the final view (omitted after no_action: same image).
Json report_rollout_json(const RolloutRecord& record, const RolloutResult& rerun,
                         const std::string& image);

// Re-run every rollout of `result` (a laxray.bench/1 JSON; `source` names it in errors) and
// write the browser into `out_dir`: index.html, report.css, report.js, data.js, img/. Written
// into a temporary folder beside out_dir and moved into place when complete, so an error leaves
// no partial output; an existing out_dir is replaced only when it holds an earlier report.
ReportSummary write_report(const Json& result, const std::string& source,
                           const std::string& out_dir, const ReportOptions& options = {});

}  // namespace laxray
