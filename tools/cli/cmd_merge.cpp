// laxray merge: combine bench shards (laxray bench --shard i/n) into the unsharded result.
#include <cstdio>
#include <memory>

#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/tools/cli/commands.hpp"

namespace laxray::cli {

Run add_merge_command(CLI::App& app) {
  struct Options {
    std::vector<std::string> inputs;
    std::string out, markdown;
    bool quiet = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub =
      app.add_subcommand("merge", "merge bench shards: equals the unsharded run (timing aside)");
  sub->add_option("inputs", opt->inputs, "shard result files (laxray bench --shard i/n -o ...)")
      ->required();
  sub->add_option("-o,--out", opt->out, "merged result JSON")->required();
  sub->add_option("--markdown", opt->markdown, "also write the Markdown table here");
  sub->add_flag("-q,--quiet", opt->quiet, "no table on stdout");
  return [opt] {
    check_output_path(opt->out, "-o");
    if (!opt->markdown.empty()) check_output_path(opt->markdown, "--markdown");
    std::vector<Json> parts;
    for (const std::string& path : opt->inputs) parts.push_back(read_json_file(path));
    const Json merged = merge_bench_results(parts, opt->inputs);
    const std::string md = write_bench_files(merged, opt->out, opt->markdown);
    if (!opt->quiet) std::fputs(md.c_str(), stdout);
    std::fprintf(stderr, "merge: %zu files, %zu rollouts -> %s\n", parts.size(),
                 merged["rollouts"].size(), opt->out.c_str());
  };
}

}  // namespace laxray::cli
