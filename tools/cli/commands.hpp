#pragma once
// Subcommands of the laxray CLI. Each add_* registers its options on `app` and returns the
// function that runs it after parsing; errors are thrown as laxray::Error and reported by main.
#include <CLI/CLI.hpp>
#include <functional>

namespace laxray::cli {

using Run = std::function<void()>;

Run add_scene_command(CLI::App& app);
Run add_render_command(CLI::App& app);
Run add_push_command(CLI::App& app);
Run add_occupancy_command(CLI::App& app);
Run add_rollout_command(CLI::App& app);
Run add_bench_command(CLI::App& app);
Run add_merge_command(CLI::App& app);
Run add_dataset_command(CLI::App& app);
Run add_plan_command(CLI::App& app);
Run add_eval_perception_command(CLI::App& app);
Run add_report_command(CLI::App& app);

}  // namespace laxray::cli
