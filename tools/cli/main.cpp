// laxray: batch simulation and benchmarking for mechanical search on shelves.
#include <cstdio>
#include <string>
#include <vector>

#include "laxray/base/error.hpp"
#include "laxray/tools/cli/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"laxray: FOSS shelf simulator, occupancy oracle, search policies and bench"};
  app.set_version_flag("--version", LAXRAY_VERSION);
  app.require_subcommand(1);
  // register every subcommand; the one that parsed runs
  std::vector<std::pair<CLI::App*, laxray::cli::Run>> commands;
  auto add = [&](laxray::cli::Run (*make)(CLI::App&)) {
    const size_t before = app.get_subcommands({}).size();
    laxray::cli::Run run = make(app);
    commands.emplace_back(app.get_subcommands({})[before], run);
  };
  add(laxray::cli::add_scene_command);
  add(laxray::cli::add_render_command);
  add(laxray::cli::add_push_command);
  add(laxray::cli::add_occupancy_command);
  add(laxray::cli::add_rollout_command);
  add(laxray::cli::add_bench_command);
  add(laxray::cli::add_merge_command);
  add(laxray::cli::add_compare_command);
  add(laxray::cli::add_dataset_command);
  add(laxray::cli::add_plan_command);
  add(laxray::cli::add_eval_perception_command);
  add(laxray::cli::add_report_command);
  add(laxray::cli::add_optimal_command);
  add(laxray::cli::add_options_command);
  add(laxray::cli::add_policies_command);
  add(laxray::cli::add_stacked_failures_command);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    // the gate's exit statuses are 0, 1 (regressed) and 2 (bad input or usage)
    const bool compare = argc > 1 && std::string(argv[1]) == "compare";
    return compare && code != 0 ? 2 : code;
  }
  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) run();
  } catch (const laxray::cli::ExitStatus& e) {
    return e.code;
  } catch (const laxray::Error& e) {
    std::fprintf(stderr, "laxray: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "laxray: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
