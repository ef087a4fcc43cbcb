// laxray compare: the success-rate gate between a baseline and a candidate bench result.
// Exit status: 0 no regression, 1 a regression, 2 bad input or usage (main.cpp maps this
// command's usage errors to 2).
#include <cstdio>
#include <memory>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench_compare.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/tools/cli/commands.hpp"

namespace laxray::cli {

Run add_compare_command(CLI::App& app) {
  struct Options {
    std::string baseline, candidate, json, markdown, write_baseline, accept_reason;
    double margin = -1;
    CompareOptions compare;
    bool quiet = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "compare",
      "success-rate gate: pair two bench results scene by scene and test for a regression "
      "(exit 0 none, 1 regressed, 2 bad input)");
  sub->add_option("baseline", opt->baseline, "the baseline bench result (laxray.bench/1)")
      ->required();
  sub->add_option("candidate", opt->candidate, "the candidate bench result, same scenes and task")
      ->required();
  sub->add_option("--alpha", opt->compare.alpha,
                  "family-wise error rate of the verdicts (Holm); intervals at 1 - alpha")
      ->default_val(0.05);
  sub->add_option("--margin", opt->margin,
                  "non-inferiority margin in points: fail where a policy's drop may exceed it")
      ->check(CLI::Range(0.0, 100.0));
  sub->add_flag("--gate-cells", opt->compare.gate_cells,
                "also fail on a cell that regressed (Holm over the cells)");
  sub->add_option("--json", opt->json, "write the report JSON here (laxray.compare/1)");
  sub->add_option("--markdown", opt->markdown, "write the Markdown report here");
  sub->add_option("--write-baseline", opt->write_baseline,
                  "when the gate passes (or the regression is accepted), write the candidate here "
                  "as the new baseline");
  sub->add_option("--accept-regression", opt->accept_reason,
                  "accept a regression for this reason (recorded in --write-baseline's file)");
  sub->add_flag("-q,--quiet", opt->quiet, "no Markdown on stdout");
  return [opt] {
    Json report, candidate;
    try {
      for (const std::string* p : {&opt->json, &opt->markdown, &opt->write_baseline})
        if (!p->empty()) check_output_path(*p, "output");
      if (!opt->accept_reason.empty() && opt->write_baseline.empty())
        throw Error(
            "compare: --accept-regression needs --write-baseline (the file it is recorded in)");
      opt->compare.margin = opt->margin;
      // the candidate is read again only to be written as the new baseline
      if (!opt->write_baseline.empty()) candidate = read_json_file(opt->candidate);
      report = compare_bench_files(opt->baseline, opt->candidate, opt->compare);
      const bool regressed = report["regressed"].get<bool>();
      const bool accepted = regressed && !opt->accept_reason.empty();
      if (accepted) report["accepted_regression"] = opt->accept_reason;
      const std::string md = compare_markdown(report);
      if (!opt->json.empty()) write_file_atomic(opt->json, report.dump(2) + "\n");
      if (!opt->markdown.empty()) write_file_atomic(opt->markdown, md);
      if (!opt->write_baseline.empty() && (!regressed || accepted)) {
        const Json out =
            accepted ? accept_regression(candidate, report, opt->accept_reason) : candidate;
        write_file_atomic(opt->write_baseline, out.dump(2) + "\n");
      }
      if (!opt->quiet) std::fputs(md.c_str(), stdout);
      std::string line = compare_summary_line(report);
      if (accepted) line += " (accepted: " + opt->accept_reason + ")";
      if (!opt->write_baseline.empty())
        line += regressed && !accepted ? "; no baseline written"
                                       : "; baseline written to " + opt->write_baseline;
      std::fprintf(stderr, "%s\n", line.c_str());
      if (regressed && !accepted) throw ExitStatus{1};
    } catch (const Error& e) {
      // bad input (or an output that cannot be written) is 2, never 1: 1 means "regressed"
      std::fprintf(stderr, "laxray: error: %s\n", e.what());
      throw ExitStatus{2};
    }
  };
}

}  // namespace laxray::cli
