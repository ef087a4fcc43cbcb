// laxray rollout: run one policy on one scene; trace.json and filmstrip.png.
#include <cstdio>
#include <memory>

#include "base/camera.hpp"
#include "base/error.hpp"
#include "bench/optimal.hpp"
#include "bench/rollout.hpp"
#include "io/atomic_file.hpp"
#include "io/scene_io.hpp"
#include "policies/fcn_perception.hpp"
#include "tools/cli/commands.hpp"
#include "tools/filmstrip.hpp"
#include "tools/plot.hpp"

namespace laxray::cli {

void write_rollout_files(const Scene& scene, const RolloutResult& r, const std::string& scene_path,
                         const std::string& out) {
  Json trace = rollout_to_json(r, true);
  trace["scene"] = scene_path;
  trace["trace_hash"] = trace_hash(r);
  std::vector<Image8> columns;
  for (const StepFrame& f : r.frames) columns.push_back(filmstrip_column(scene.model.camera, f));
  write_png8(out + "/filmstrip.png", stack_horizontal(columns, 4));
  write_file_atomic(out + "/trace.json", trace.dump(2) + "\n");
}

Run add_rollout_command(CLI::App& app) {
  struct Options {
    std::string scene, policy, out;
    int horizon = 1, max_actions = 10;
    double reveal = 0.9;
    std::string perception = "oracle", fcn_model = "models/fcn.onnx";
    std::string der_entropy = "paper", der_lookahead = "tree", der_tie_break = "area";
    std::string der_prediction = "image", der_cover_rule = "dar";
    UnveilOptions unveil;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub =
      app.add_subcommand("rollout", "run a policy on a scene: trace.json + filmstrip.png");
  sub->add_option("scene", opt->scene, "scene file")->required();
  sub->add_option("--policy", opt->policy,
                  "scan, gupta, mdar, dar, der, der1, der2, der3, ..., unveil, or optimal "
                  "(privileged)")
      ->required();
  sub->add_option("--horizon", opt->horizon, "DER-n horizon n (with --policy der)");
  sub->add_option("--max-actions", opt->max_actions, "action budget");
  sub->add_option("--reveal", opt->reveal, "visible fraction that counts as revealed");
  sub->add_option("--out", opt->out, "output folder")->required();
  sub->add_option("--perception", opt->perception, "oracle | fcn (default oracle)");
  sub->add_option("--fcn-model", opt->fcn_model, "ONNX model for --perception fcn");
  sub->add_option("--der-entropy", opt->der_entropy, "DER-n objective: paper | normalised");
  sub->add_option("--der-lookahead", opt->der_lookahead, "DER-n lookahead: tree | greedy");
  sub->add_option("--der-tie-break", opt->der_tie_break, "DER-n ties: area | first");
  sub->add_option("--der-cover-rule", opt->der_cover_rule,
                  "DER-n and a partly seen target: dar (never cover it more) | none");
  sub->add_option("--der-prediction", opt->der_prediction,
                  "DER-n next observation: image | simulator (privileged, for ablations)");
  sub->add_option("--unveil-horizon", opt->unveil.horizon, "unveil: pushes looked ahead (1)");
  sub->add_option("--unveil-visible", opt->unveil.visible,
                  "unveil: seen share of a pose that counts as revealed (0.9)");
  sub->add_option("--unveil-object-weight", opt->unveil.object_weight,
                  "unveil: value factor per object in a pose's way (0.5)");
  sub->add_option("--unveil-discount", opt->unveil.discount, "unveil: per-step discount (0.95)");
  sub->add_option("--unveil-sweep", opt->unveil.sweep, "unveil: the sweep rule, true | false");
  sub->add_option("--unveil-pose-gain", opt->unveil.pose_gain,
                  "unveil: gain from pose values (true) or DAR's area reduction (false)");
  return [opt] {
    const Scene scene = read_scene_file(opt->scene);
    if (opt->perception != "oracle" && opt->perception != "fcn")
      throw Error("--perception must be oracle or fcn (got \"" + opt->perception + "\")");
    OraclePerception oracle;
    std::unique_ptr<FcnPerception> fcn;
    if (opt->perception == "fcn")
      fcn = std::make_unique<FcnPerception>(std::make_shared<const FcnModel>(opt->fcn_model));
    Perception& perception = fcn ? static_cast<Perception&>(*fcn) : oracle;
    PolicyOptions options;
    options.horizon = opt->horizon;
    options.der.entropy = parse_der_entropy(opt->der_entropy, "--der-entropy");
    options.der.lookahead = parse_der_lookahead(opt->der_lookahead, "--der-lookahead");
    options.der.tie_break = parse_der_tie_break(opt->der_tie_break, "--der-tie-break");
    options.der.cover_rule = parse_der_cover_rule(opt->der_cover_rule, "--der-cover-rule");
    options.unveil = opt->unveil;
    if (opt->der_prediction != "image" && opt->der_prediction != "simulator")
      throw Error("--der-prediction must be image or simulator (got \"" + opt->der_prediction +
                  "\")");
    std::unique_ptr<SimulatorPrediction> true_next;
    if (opt->der_prediction == "simulator") {
      true_next = std::make_unique<SimulatorPrediction>(scene.model);
      options.next_observation = true_next.get();
    }
    RolloutConfig config;
    config.true_prediction = true_next.get();
    config.max_actions = opt->max_actions;
    config.reveal = opt->reveal;
    config.keep_frames = true;
    // the optimum is the harness's privileged planner, not a policy (bench/optimal.hpp)
    std::unique_ptr<Policy> policy;
    if (opt->policy != kOptimalName) policy = make_policy(opt->policy, perception, options);
    ensure_output_dir(opt->out);
    const RolloutResult r = policy ? run_rollout(scene, *policy, config)
                                   : run_optimal_rollout(scene, config, OptimalOptions{});
    write_rollout_files(scene, r, opt->scene, opt->out);
    std::printf("%s: %s after %zu actions (%s), visible %.3f, %.3f s -> %s\n", r.policy.c_str(),
                r.success ? "success" : "failure", r.steps.size(), r.termination.c_str(),
                r.final_visible_fraction, r.seconds, opt->out.c_str());
  };
}

}  // namespace laxray::cli
