// laxray bench: the paper's Table I protocol (or any sweep of it) in one command.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <utility>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_options.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/tools/cli/commands.hpp"

namespace laxray::cli {

namespace {

// set by SIGTERM (Slurm sends it before it kills a pre-empted or timed-out task): the bench
// stops starting rollouts and checkpoints the finished ones (a lock-free atomic store is
// async-signal-safe)
std::atomic<bool> stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void request_stop(int) {
  stop_requested.store(true);
}

struct Options {
  std::vector<std::string> policies, settings;
  int threads = 0;
  double checkpoint_seconds = 30;
  // the protocol's flags as given (--scenes, --max-actions, ...; a list row's --occluders
  // 2,4 as its items), by their row's key
  std::map<std::string, std::string> protocol;
  std::map<std::string, std::vector<std::string>> protocol_lists;
  std::string config, shard, out, markdown, noise, traces;
  bool resume = false, quiet = false;
};

// the flags that override a scenario file's keys: applied only when given
struct Overrides {
  CLI::Option *policies, *shard;
  std::vector<std::pair<std::string, CLI::Option*>> protocol;  // row key, its flag
};

// the protocol's flags (those a scenario file may also set); one per row of the top-level table
// (bench_options.hpp), which names its default and is applied through it
Overrides add_protocol_options(CLI::App* sub, Options& opt) {
  Overrides o;
  // the defaults are BenchConfig's
  const BenchConfig defaults;
  auto commas = [](const auto& items) {
    std::string t;
    for (const auto& x : items) {
      std::ostringstream item;
      item << x;
      t += (t.empty() ? "" : ",") + item.str();
    }
    return t;
  };
  o.policies = sub->add_option("--policies", opt.policies,
                               "comma list (default " + commas(defaults.policies) + "; any of " +
                                   policy_names_text() + "; `laxray policies`)")
                   ->delimiter(',');
  for (const auto& row : bench_section("", "bench").table->rows()) {
    std::string flag = "--" + row.spec.key;
    std::replace(flag.begin(), flag.end(), '_', '-');
    const OptionValue def = row.get(defaults);
    if (row.spec.kind == OptionKind::kIntList) {
      // a comma list, as the command line writes it: --occluders 2,4,6
      const std::string items = def.integers.empty() ? "none" : commas(def.integers);
      const std::string help = row.spec.doc + " (comma list; default " + items + ")";
      o.protocol.push_back(
          {row.spec.key, sub->add_option(flag, opt.protocol_lists[row.spec.key], help)
                             ->delimiter(',')
                             ->type_name("INT")});
      continue;
    }
    const std::string help = row.spec.doc + " (default " + row.spec.format(def) + ")";
    o.protocol.push_back({row.spec.key, sub->add_option(flag, opt.protocol[row.spec.key], help)});
  }
  o.shard = sub->add_option("--shard", opt.shard, "run shard i of n (0-based), e.g. 0/4");
  sub->add_option("--config", opt.config,
                  "scenario JSON (scenarios/*.json) with any of these options and a \"generator\" "
                  "object; flags override it");
  sub->add_option("--noise", opt.noise,
                  "sensor-noise model JSON (engine/noise.hpp; default: no noise)");
  sub->add_option("--set", opt.settings,
                  "section.key=value over the scenario file, e.g. belief.samples=16 (repeatable; "
                  "`laxray options` lists every key)");
  return o;
}

// how the run goes and where its results go
void add_run_options(CLI::App* sub, Options& opt) {
  sub->add_option("--threads", opt.threads, "OpenMP threads (default: the OpenMP default)");
  sub->add_option("-o,--out", opt.out, "result JSON (bench/BENCH_SCHEMA.md)");
  sub->add_option("--markdown", opt.markdown, "also write the Markdown table here");
  sub->add_flag("--resume", opt.resume,
                "continue from the rollouts already in the -o file (same configuration)");
  sub->add_option("--checkpoint-seconds", opt.checkpoint_seconds,
                  "write the finished rollouts to -o at most this often (default 30; 0: after "
                  "every finished scene)");
  sub->add_flag("-q,--quiet", opt.quiet, "no progress on stderr, no table on stdout");
  sub->add_option("--traces", opt.traces,
                  "also write every rollout's trace.json (with push diagnostics: stop, chain, "
                  "unseen objects in it) to this folder as POLICY_OCCLUDERS_SCENE.json");
}

// the scenario file's configuration with the given flags over it, finalized
BenchConfig bench_config_of(const Options& opt, const Overrides& o) {
  BenchConfig config;
  if (!opt.config.empty()) apply_bench_config_json(config, read_json_file(opt.config), opt.config);
  if (o.policies->count()) config.policies = opt.policies;
  for (const auto& [key, flag] : o.protocol) {
    if (!flag->count()) continue;
    const auto list = opt.protocol_lists.find(key);
    std::string text = list == opt.protocol_lists.end() ? opt.protocol.at(key) : "";
    if (list != opt.protocol_lists.end())
      for (const std::string& item : list->second) text += (text.empty() ? "" : ",") + item;
    apply_bench_flag(config, key, text, flag->get_name());
  }
  if (!opt.noise.empty())
    config.noise = noise_model_from_json(read_json_file(opt.noise), opt.noise);
  if (o.shard->count()) parse_shard(opt.shard, config.shard_index, config.shard_count);
  for (const std::string& s : opt.settings) apply_bench_setting(config, s, "--set");
  finalize_bench_config(config);
  return config;
}

// --resume: the rollouts already in -o, when it was written with the same configuration
void resume_from_out(const Options& opt, const BenchConfig& config, BenchRunOptions& run) {
  if (opt.out.empty()) throw Error("--resume needs -o (the file to continue)");
  if (is_write_through(opt.out)) throw Error("--resume: -o " + opt.out + " is not a regular file");
  if (!std::filesystem::exists(opt.out)) {
    if (!opt.quiet)
      std::fprintf(stderr, "bench: %s does not exist yet; starting from scratch\n",
                   opt.out.c_str());
    return;
  }
  const Json previous = read_json_file(opt.out);
  const BenchConfig before = bench_config_from_result(previous, opt.out);
  const Json a = bench_config_to_json(before), b = bench_config_to_json(config);
  if (a != b) {
    std::string key = Json::diff(a, b).at(0).at("path").get<std::string>();
    std::replace(key.begin(), key.end(), '/', '.');
    throw Error("--resume: " + opt.out + " was written with another configuration (config" + key +
                " differs); remove it or drop --resume");
  }
  run.resume = bench_rollouts_from_result(previous, opt.out);
  if (!opt.quiet)
    std::fprintf(stderr, "bench: resuming %s: %zu rollouts already done\n", opt.out.c_str(),
                 run.resume.size());
}

// threads, traces, resume, progress and checkpoints of the run
BenchRunOptions run_options_of(const Options& opt, const BenchConfig& config) {
  BenchRunOptions run;
  run.threads = opt.threads;
  std::signal(SIGTERM, request_stop);
  run.stop = &stop_requested;
  if (!opt.traces.empty()) {
    ensure_output_dir(opt.traces);
    run.traces_dir = opt.traces;
  }
  if (opt.resume) resume_from_out(opt, config, run);
  if (!opt.quiet) {
    run.progress = [](const std::string& line) {
      std::fprintf(stderr, "%s\n", line.c_str());
      std::fflush(stderr);
    };
  }
  // the test hook of scripts/test-slurm: held after the first finished rollout while the file
  // LAXRAY_BENCH_HOLD_FILE exists (said on stderr, so a test can wait for it)
  if (const char* hold = std::getenv("LAXRAY_BENCH_HOLD_FILE"); hold && *hold) {
    const std::string file = hold;
    run.hold = [file, said = false]() mutable {
      const bool held = std::filesystem::exists(file);
      if (held && !said) {
        said = true;
        std::fprintf(stderr, "bench: held while %s exists (LAXRAY_BENCH_HOLD_FILE)\n",
                     file.c_str());
        std::fflush(stderr);
      }
      return held;
    };
  }
  // checkpoints go to a regular -o file only (a FIFO or /dev/stdout gets the result once)
  run.checkpoint_interval = opt.checkpoint_seconds;
  if (!opt.out.empty() && !is_write_through(opt.out)) {
    const std::string out = opt.out;
    run.checkpoint = [out](const Json& partial) { write_file_atomic(out, partial.dump(2) + "\n"); };
  }
  return run;
}

}  // namespace

Run add_bench_command(CLI::App& app) {
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "bench", "run the Table I protocol: policies x occluder counts x seeded scenes, in parallel");
  const Overrides overrides = add_protocol_options(sub, *opt);
  add_run_options(sub, *opt);
  return [=] {
    const BenchConfig config = bench_config_of(*opt, overrides);
    if (opt->threads < 0) throw Error("--threads must be >= 0 (0: the OpenMP default)");
    if (!(opt->checkpoint_seconds >= 0) || !std::isfinite(opt->checkpoint_seconds))
      throw Error("--checkpoint-seconds must be a finite number >= 0");
    if (!opt->out.empty()) check_output_path(opt->out, "-o");
    if (!opt->markdown.empty()) check_output_path(opt->markdown, "--markdown");
    const BenchResult result = run_bench(config, run_options_of(*opt, config));
    const std::string md = write_bench_files(bench_result_json(result), opt->out, opt->markdown);
    if (!opt->quiet) std::fputs(md.c_str(), stdout);
  };
}

}  // namespace laxray::cli
