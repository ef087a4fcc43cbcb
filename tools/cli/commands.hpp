#pragma once
// Subcommands of the laxray CLI. Each add_* registers its options on `app` and returns the
// function that runs it after parsing; errors are thrown as laxray::Error and reported by main.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace laxray {
struct Scene;
struct RolloutResult;
}  // namespace laxray

namespace laxray::cli {

using Run = std::function<void()>;
// thrown by a command to end with this exit status once its output is written (compare's 1 and 2)
struct ExitStatus {
  int code = 0;
};

Run add_scene_command(CLI::App& app);
Run add_render_command(CLI::App& app);
Run add_push_command(CLI::App& app);
Run add_occupancy_command(CLI::App& app);
Run add_rollout_command(CLI::App& app);
Run add_bench_command(CLI::App& app);
Run add_merge_command(CLI::App& app);
Run add_compare_command(CLI::App& app);
Run add_dataset_command(CLI::App& app);
Run add_plan_command(CLI::App& app);
Run add_eval_perception_command(CLI::App& app);
Run add_report_command(CLI::App& app);
Run add_optimal_command(CLI::App& app);
Run add_options_command(CLI::App& app);
Run add_policies_command(CLI::App& app);
Run add_stacked_failures_command(CLI::App& app);

// trace.json and filmstrip.png of a rollout (with frames) in `out` (which exists)
void write_rollout_files(const Scene& scene, const RolloutResult& r, const std::string& scene_path,
                         const std::string& out);

}  // namespace laxray::cli
