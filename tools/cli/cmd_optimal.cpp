// laxray optimal: the privileged optimum of one scene: its shortest plan (printed, plan.json),
// and the plan's rollout (trace.json, filmstrip.png).
#include <cstdio>
#include <memory>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench_options.hpp"
#include "laxray/bench/optimal_rollout.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/scene_io.hpp"
#include "laxray/tools/cli/commands.hpp"

namespace laxray::cli {

namespace {

Json plan_json(const OptimalResult& r, const std::string& scene_path, int max_actions,
               double reveal, const OptimalOptions& o) {
  Json pushes = Json::array();
  for (const OptimalPush& p : r.plan)
    if (p.kind == ActionKind::kPickPlace)
      pushes.push_back({{"object", p.object},
                        {"kind", "pick_place"},
                        {"label", p.pick_place.label},
                        {"dx", p.pick_place.dx},
                        {"dz", p.pick_place.dz},
                        {"onto", p.pick_place.onto},
                        {"onto_object", p.onto},
                        {"source", p.source}});
    else
      pushes.push_back({{"object", p.object},
                        {"label", p.action.label},
                        {"side", p.action.side},
                        {"distance", p.action.distance},
                        {"source", p.source}});
  return Json{{"scene", scene_path},
              {"max_actions", max_actions},
              {"reveal", reveal},
              {"half_steps", o.half_steps},
              {"max_states", o.max_states},
              {"beam_width", o.beam_width},
              {"status", optimal_status_name(r.status)},
              {"pushes",
               r.plan.empty() && r.status != OptimalStatus::kSolved ? Json() : Json(r.plan.size())},
              {"depth_searched", r.depth},
              {"plan", pushes},
              {"states", r.states},
              {"expansions", r.expansions},
              {"visibility_tests", r.visibility_tests},
              {"initial_visible_fraction", r.initial_visible_fraction},
              {"final_visible_fraction", r.final_visible_fraction},
              {"seconds", r.seconds}};
}

}  // namespace

Run add_optimal_command(CLI::App& app) {
  struct Options {
    std::string scene, out;
    int max_actions = kDefaultMaxActions;
    double reveal = kDefaultReveal;
    long max_states = OptimalOptions{}.max_states;
    int beam_width = OptimalOptions{}.beam_width;
    bool no_half_steps = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "optimal",
      "the fewest pushes that reveal a scene's target, seen with the true state (privileged): "
      "plan.json, trace.json, filmstrip.png");
  sub->add_option("scene", opt->scene, "scene file")->required();
  sub->add_option("--out", opt->out, "output folder")->required();
  sub->add_option("--max-actions", opt->max_actions,
                  "action budget (default " + std::to_string(kDefaultMaxActions) + ")");
  sub->add_option("--reveal", opt->reveal, "visible fraction that counts as revealed");
  sub->add_option("--max-states", opt->max_states, "states to search before giving up");
  sub->add_option("--beam-width", opt->beam_width,
                  "after giving up, states per level of the beam that may still find a plan (0: "
                  "none)");
  sub->add_flag("--no-half-steps", opt->no_half_steps,
                "leave out the half-distance pushes (an ablation)");
  return [opt] {
    const Scene scene = read_scene_file(opt->scene);
    // the protocol's rows hold the ranges (bench_options.hpp)
    OptionValue actions, reveal;
    actions.integer = opt->max_actions;
    reveal.real = opt->reveal;
    protocol_spec("max_actions", "--max-actions").check(actions, "--max-actions");
    protocol_spec("reveal", "--reveal").check(reveal, "--reveal");
    if (opt->max_states < 1) throw Error("--max-states must be >= 1");
    if (opt->beam_width < 0) throw Error("--beam-width must be >= 0");
    OptimalOptions options;
    options.max_states = opt->max_states;
    options.beam_width = opt->beam_width;
    options.half_steps = !opt->no_half_steps;
    RolloutConfig config;
    config.max_actions = opt->max_actions;
    config.reveal = opt->reveal;
    config.keep_frames = true;
    ensure_output_dir(opt->out);
    OptimalResult plan;
    const RolloutResult r = run_optimal_rollout(scene, config, options, &plan);
    write_rollout_files(scene, r, opt->scene, opt->out);
    write_file_atomic(
        opt->out + "/plan.json",
        plan_json(plan, opt->scene, opt->max_actions, opt->reveal, options).dump(2) + "\n");
    if (plan.status == OptimalStatus::kSolved) {
      std::printf("optimal: %zu push(es) reveal the target (visible %.3f -> %.3f)\n",
                  plan.plan.size(), plan.initial_visible_fraction, plan.final_visible_fraction);
    } else if (plan.status == OptimalStatus::kUnsolvable) {
      std::printf(
          "optimal: no plan of at most %d pushes reveals the target (proven, %d searched)\n",
          opt->max_actions, plan.depth);
    } else if (plan.status == OptimalStatus::kBound) {
      std::printf(
          "optimal: %zu push(es) reveal the target, found by the beam after the state "
          "limit: not proven shortest (every plan of at most %d pushes excluded)\n",
          plan.plan.size(), plan.depth);
    } else {
      std::printf("optimal: gave up after %ld states; every plan of at most %d pushes excluded\n",
                  plan.states, plan.depth);
    }
    for (size_t k = 0; k < plan.plan.size(); ++k) {
      const OptimalPush& p = plan.plan[k];
      if (p.kind == ActionKind::kPickPlace) {
        std::printf("  %zu. pick object %d (label %d), move (%+.4f, %+.4f) m onto %s (%s)\n", k + 1,
                    p.object, p.pick_place.label, p.pick_place.dx, p.pick_place.dz,
                    p.onto < 0 ? "the floor" : ("object " + std::to_string(p.onto)).c_str(),
                    p.source.c_str());
        continue;
      }
      std::printf("  %zu. object %d (label %d), blade %s, %+.4f m (%s)\n", k + 1, p.object,
                  p.action.label, p.action.side < 0 ? "left" : "right", p.action.distance,
                  p.source.c_str());
    }
    std::printf("%ld states, %ld expansions, %ld visibility tests, %.3f s -> %s\n", plan.states,
                plan.expansions, plan.visibility_tests, plan.seconds, opt->out.c_str());
  };
}

}  // namespace laxray::cli
