// laxray rollout: run one policy on one scene; trace.json and filmstrip.png. With --config it
// replays one rollout of a protocol exactly as `laxray bench` ran it (same trace hash).
#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "laxray/base/camera.hpp"
#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/rollout.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/io/fcn_model_card.hpp"
#include "laxray/io/scene_io.hpp"
#include "laxray/perception/fcn_perception.hpp"
#include "laxray/privileged/optimal.hpp"
#include "laxray/tools/cli/commands.hpp"
#include "laxray/tools/filmstrip.hpp"
#include "laxray/tools/plot.hpp"

namespace laxray::cli {

namespace {

// the trace (with `protocol`, the replayed bench rollout's coordinates, unless null) and the
// filmstrip
void write_trace_and_filmstrip(const Scene& scene, const RolloutResult& r,
                               const std::string& scene_path, const std::string& out,
                               const Json& protocol) {
  Json trace = rollout_to_json(r, true);
  trace["scene"] = scene_path;
  if (!protocol.is_null()) trace["protocol"] = protocol;
  trace["trace_hash"] = trace_hash(r);
  std::vector<Image8> columns;
  for (const StepFrame& f : r.frames) columns.push_back(filmstrip_column(scene.model.camera, f));
  write_png8(out + "/filmstrip.png", stack_horizontal(columns, 4));
  write_file_atomic(out + "/trace.json", trace.dump(2) + "\n");
}

// one line per pick-and-place step ("step 2: pick label 3 (objects[1]) -> on label 2: placed");
// nothing for a rollout of pushes only
void print_pick_places(const RolloutResult& r) {
  for (size_t k = 0; k < r.steps.size(); ++k) {
    const StepRecord& s = r.steps[k];
    if (s.kind != ActionKind::kPickPlace) continue;
    const std::string onto =
        s.pick_place.onto == kNoObject ? "floor" : "on label " + std::to_string(s.pick_place.onto);
    std::printf("  step %zu: pick label %d (objects[%d]) by (%+.3f, %+.3f) m -> %s: %s%s%s\n",
                k + 1, s.pick_place.label, s.object, s.pick_place.dx, s.pick_place.dz, onto.c_str(),
                pick_place_outcome_name(s.outcome), s.reason.empty() ? "" : " (",
                s.reason.empty() ? "" : (s.reason + ")").c_str());
  }
}

}  // namespace

void write_rollout_files(const Scene& scene, const RolloutResult& r, const std::string& scene_path,
                         const std::string& out) {
  write_trace_and_filmstrip(scene, r, scene_path, out, Json());
}

namespace {

// --config FILE --occluders N --scene K: the bench's rollout of that protocol, its scene
// written beside the trace so it can be opened on its own
void replay_bench_rollout(const std::string& config_path, const std::string& policy_name,
                          int occluders, int scene_index, const std::string& out) {
  BenchConfig cfg;
  // a scenario file, or a bench result (its "config" is a scenario file of the run)
  const Json file = read_json_file(config_path);
  const bool result = file.is_object() && file.contains("config") && file.contains("rollouts");
  apply_bench_config_json(cfg, result ? file["config"] : file,
                          result ? config_path + ".config" : config_path);
  finalize_bench_config(cfg);
  const std::string policy = canonical_policy_name(policy_name, 1);
  if (std::find(cfg.occluders.begin(), cfg.occluders.end(), occluders) == cfg.occluders.end())
    throw Error("--occluders " + std::to_string(occluders) + " is not one of " + config_path +
                "'s occluder counts");
  if (scene_index < 0 || scene_index >= cfg.scenes)
    throw Error("--scene " + std::to_string(scene_index) + " is outside " + config_path +
                "'s scenes (0.." + std::to_string(cfg.scenes - 1) + ")");
  if (policy != kOptimalName) {
    OraclePerception probe;  // throws naming an unknown policy before anything is written
    (void)make_policy(policy, probe);
  }
  const uint64_t seed = bench_scene_seed(cfg.seed, occluders, scene_index);
  const Scene scene = generate_bench_scene(cfg, occluders, seed);
  std::vector<std::shared_ptr<const SilhouetteCache>> caches;
  const size_t c = bench_silhouette_cache(caches, scene, cfg.pose_grid);
  std::shared_ptr<const FcnModel> fcn_model;
  if (cfg.perception == "fcn") fcn_model = load_fcn_model(cfg.fcn_model);
  ensure_output_dir(out);
  const RolloutResult r = run_bench_rollout(cfg, policy, scene, seed, caches[c], fcn_model, true);
  write_file_atomic(out + "/scene.json", scene_to_json(scene).dump(2) + "\n");
  write_trace_and_filmstrip(scene, r, out + "/scene.json", out,
                            Json{{"config", config_path},
                                 {"occluders", occluders},
                                 {"scene", scene_index},
                                 {"scene_seed", seed}});
  std::printf(
      "%s, %d occluders, scene %d (seed %llu): %s after %zu actions (%s), visible "
      "%.3f, trace %s -> %s\n",
      r.policy.c_str(), occluders, scene_index, static_cast<unsigned long long>(seed),
      r.success ? "success" : "failure", r.steps.size(), r.termination.c_str(),
      r.final_visible_fraction, trace_hash(r).c_str(), out.c_str());
  print_pick_places(r);
}

}  // namespace

namespace {

struct Options {
  std::string scene, policy, out, config;
  int occluders = -1, scene_index = -1;
  int horizon = 1, max_actions = kDefaultMaxActions;
  double reveal = kDefaultReveal;
  std::string perception = "oracle", fcn_model = "models/fcn.onnx";
  // section.key=value over the protocol's defaults (--set, and the --der-* / --unveil-* flags)
  std::vector<std::string> settings;
};

// the policy options of a rollout on a scene file (a protocol file sets them all with --config)
void add_policy_options(CLI::App* sub, Options& opt) {
  sub->add_option("--horizon", opt.horizon, "DER-n horizon n (with --policy der)");
  sub->add_option("--max-actions", opt.max_actions, "action budget");
  sub->add_option("--reveal", opt.reveal, "visible fraction that counts as revealed");
  sub->add_option("--perception", opt.perception, "oracle | fcn (default oracle)");
  sub->add_option("--fcn-model", opt.fcn_model, "ONNX model for --perception fcn");
  sub->add_option("--set", opt.settings,
                  "section.key=value, e.g. belief.samples=16 (repeatable; `laxray options`)");
  // the older flags: each one a --set of its key
  const std::pair<const char*, const char*> aliases[] = {
      {"--der-entropy", "der.entropy"},          {"--der-lookahead", "der.lookahead"},
      {"--der-tie-break", "der.tie_break"},      {"--der-cover-rule", "der.cover_rule"},
      {"--der-prediction", "der.prediction"},    {"--unveil-horizon", "unveil.horizon"},
      {"--unveil-visible", "unveil.visible"},    {"--unveil-object-weight", "unveil.object_weight"},
      {"--unveil-discount", "unveil.discount"},  {"--unveil-sweep", "unveil.sweep"},
      {"--unveil-pose-gain", "unveil.pose_gain"}};
  for (const auto& [flag, key] : aliases) {
    const std::string k = key;
    sub->add_option_function<std::string>(
        flag, [&opt, k](const std::string& v) { opt.settings.push_back(k + "=" + v); },
        "as --set " + k + "=...");
  }
}

// a rollout of --policy on the scene file, with the command's options
void rollout_on_scene_file(const Options& opt) {
  const Scene scene = read_scene_file(opt.scene);
  if (opt.perception != "oracle" && opt.perception != "fcn")
    throw Error("--perception must be oracle or fcn (got \"" + opt.perception + "\")");
  OraclePerception oracle;
  std::unique_ptr<FcnPerception> fcn;
  if (opt.perception == "fcn") fcn = std::make_unique<FcnPerception>(load_fcn_model(opt.fcn_model));
  Perception& perception = fcn ? static_cast<Perception&>(*fcn) : oracle;
  // the options as a bench protocol holds them (the same tables, the same checks)
  BenchConfig protocol;
  protocol.reveal = opt.reveal;
  for (const std::string& s : opt.settings) apply_bench_setting(protocol, s, "--set");
  PolicyOptions options = bench_policy_options(protocol);
  options.horizon = opt.horizon;
  std::unique_ptr<SimulatorPrediction> true_next;
  if (protocol.der_prediction == "simulator") {
    true_next = std::make_unique<SimulatorPrediction>(scene.model);
    options.next_observation = true_next.get();
  }
  RolloutConfig config;
  config.true_prediction = true_next.get();
  config.max_actions = opt.max_actions;
  config.reveal = opt.reveal;
  config.threshold = protocol.counting.threshold;
  config.keep_frames = true;
  // the optimum is the harness's privileged planner, not a policy (privileged/optimal.hpp)
  std::unique_ptr<Policy> policy;
  if (opt.policy != kOptimalName) policy = make_policy(opt.policy, perception, options);
  ensure_output_dir(opt.out);
  const RolloutResult r = policy ? run_rollout(scene, *policy, config)
                                 : run_optimal_rollout(scene, config, OptimalOptions{});
  write_rollout_files(scene, r, opt.scene, opt.out);
  std::printf("%s: %s after %zu actions (%s), visible %.3f, %.3f s -> %s\n", r.policy.c_str(),
              r.success ? "success" : "failure", r.steps.size(), r.termination.c_str(),
              r.final_visible_fraction, r.seconds, opt.out.c_str());
  print_pick_places(r);
}

}  // namespace

Run add_rollout_command(CLI::App& app) {
  auto opt = std::make_shared<Options>();
  CLI::App* sub =
      app.add_subcommand("rollout", "run a policy on a scene: trace.json + filmstrip.png");
  CLI::Option* o_scene = sub->add_option("scene", opt->scene, "scene file (or --config)");
  CLI::Option* o_config = sub->add_option(
      "--config", opt->config,
      "scenario file or bench result: replay the bench's rollout of --occluders N --scene K "
      "under it (instead of a scene file; every option comes from the file)");
  CLI::Option* o_occ =
      sub->add_option("--occluders", opt->occluders, "with --config: the occluder count");
  CLI::Option* o_k =
      sub->add_option("--scene", opt->scene_index, "with --config: the scene index (0-based)");
  sub->add_option("--policy", opt->policy, policy_names_text() + " (`laxray policies`)")
      ->required();
  sub->add_option("--out", opt->out, "output folder")->required();
  add_policy_options(sub, *opt);
  // every policy option of the command: a protocol file sets them all
  std::vector<CLI::Option*> own;
  for (CLI::Option* o : sub->get_options())
    if (o != o_scene && o != o_config && o != o_occ && o != o_k && o->get_name() != "--policy" &&
        o->get_name() != "--out" && o->get_name() != "--help")
      own.push_back(o);
  return [opt, o_scene, o_config, o_occ, o_k, own] {
    if (o_config->count() > 0) {
      if (o_scene->count() > 0) throw Error("rollout: give a scene file or --config, not both");
      if (o_occ->count() == 0 || o_k->count() == 0)
        throw Error("rollout: --config needs --occluders N and --scene K");
      for (const CLI::Option* o : own)
        if (o->count() > 0)
          throw Error("rollout: " + o->get_name() +
                      " cannot be combined with --config (the scenario file sets it)");
      replay_bench_rollout(opt->config, opt->policy, opt->occluders, opt->scene_index, opt->out);
      return;
    }
    if (o_scene->count() == 0) throw Error("rollout: a scene file (or --config) is required");
    if (o_occ->count() > 0 || o_k->count() > 0)
      throw Error("rollout: --occluders and --scene go with --config");
    rollout_on_scene_file(*opt);
  };
}

}  // namespace laxray::cli
