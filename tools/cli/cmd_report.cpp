// laxray report: a static rollout browser (HTML, opens from disk) over a bench result.
#include <cstdio>
#include <memory>

#include "laxray/io/json_util.hpp"
#include "laxray/tools/cli/commands.hpp"
#include "laxray/tools/report.hpp"

namespace laxray::cli {

Run add_report_command(CLI::App& app) {
  struct Options {
    std::string result, out;
    int threads = 0;
    bool quiet = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "report", "rollout browser over a bench result: re-runs every rollout from its seed");
  sub->add_option("result", opt->result, "bench result JSON (laxray.bench/1)")->required();
  sub->add_option("--out", opt->out, "output folder (index.html opens from disk)")->required();
  sub->add_option("--threads", opt->threads, "OpenMP threads (default: the OpenMP default)");
  sub->add_flag("-q,--quiet", opt->quiet, "no progress on stderr");
  return [opt] {
    const Json result = read_json_file(opt->result);
    ReportOptions options;
    options.threads = opt->threads;
    if (!opt->quiet)
      options.progress = [](const std::string& line) {
        std::fprintf(stderr, "%s\n", line.c_str());
      };
    const ReportSummary s = write_report(result, opt->result, opt->out, options);
    std::printf(
        "report: %ld rollouts re-run (trace hashes match), %ld frames, %.1f MB in %.1f s -> "
        "%s/index.html\n",
        s.rollouts, s.frames, s.bytes / 1e6, s.seconds, opt->out.c_str());
  };
}

}  // namespace laxray::cli
