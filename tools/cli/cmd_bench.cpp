// laxray bench: the paper's Table I protocol (or any sweep of it) in one command.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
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
  std::vector<int> occluders, horizons;
  int scenes = 50, threads = 0, max_actions = 10;
  uint64_t seed = 0;
  double reveal = kDefaultReveal, checkpoint_seconds = 30;
  std::string perception = "oracle", fcn_model, config, shard, out, markdown, noise, traces;
  bool resume = false, quiet = false;
};

// the flags that override a scenario file's keys: applied only when given
struct Overrides {
  CLI::Option *policies, *occluders, *scenes, *seed, *max_actions, *reveal, *horizons, *perception,
      *fcn_model, *shard;
};

// the protocol's flags (those a scenario file may also set)
Overrides add_protocol_options(CLI::App* sub, Options& opt) {
  Overrides o;
  o.policies = sub->add_option("--policies", opt.policies,
                               "comma list (default scan,gupta,mdar,dar,der1,der2,der3; any of " +
                                   policy_names_text() + "; `laxray policies`)")
                   ->delimiter(',');
  o.occluders = sub->add_option("--occluders", opt.occluders, "occluder counts (default 2,4,6,8)")
                    ->delimiter(',');
  o.scenes = sub->add_option("--scenes", opt.scenes, "scenes per occluder count (default 50)");
  o.seed = sub->add_option("--seed", opt.seed, "base seed (default 0)");
  o.max_actions = sub->add_option("--max-actions", opt.max_actions, "action budget (default 10)");
  o.reveal = sub->add_option("--reveal", opt.reveal,
                             "visible fraction that counts as revealed (default 0.9)");
  o.horizons =
      sub->add_option("--horizons", opt.horizons, "DER sweep: adds der<h> for each h, e.g. 1,2,3")
          ->delimiter(',');
  o.perception = sub->add_option("--perception", opt.perception, "oracle | fcn (default oracle)");
  o.fcn_model = sub->add_option("--fcn-model", opt.fcn_model,
                                "ONNX model for --perception fcn (default models/fcn.onnx)");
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
  if (o.occluders->count()) config.occluders = opt.occluders;
  if (o.scenes->count()) config.scenes = opt.scenes;
  if (o.seed->count()) config.seed = opt.seed;
  if (o.max_actions->count()) config.max_actions = opt.max_actions;
  if (o.reveal->count()) config.reveal = opt.reveal;
  if (o.horizons->count()) config.horizons = opt.horizons;
  if (o.perception->count()) config.perception = opt.perception;
  if (o.fcn_model->count()) config.fcn_model = opt.fcn_model;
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
