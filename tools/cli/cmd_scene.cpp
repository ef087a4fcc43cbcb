// laxray scene: generate a seeded scene file.
#include <cstdio>
#include <memory>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/io/scene_io.hpp"
#include "laxray/tools/cli/commands.hpp"

namespace laxray::cli {

Run add_scene_command(CLI::App& app) {
  struct Options {
    int occluders = 4;
    uint64_t seed = 0;
    std::string config, out;
    std::vector<std::string> settings;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("scene", "generate a seeded scene (target hidden at t = 0)");
  sub->add_option("--occluders,-n", opt->occluders, "number of occluding objects")->required();
  sub->add_option("--seed,-s", opt->seed, "random seed")->required();
  sub->add_option("--config", opt->config, "generator settings (JSON object; see scenarios/)");
  sub->add_option("--set", opt->settings,
                  "generator.KEY=VALUE over --config (repeatable; `laxray options`, section "
                  "generator; e.g. --set generator.stacked=true)");
  sub->add_option("-o,--out", opt->out, "output scene file")->required();
  return [opt] {
    GeneratorConfig config;
    if (!opt->config.empty()) {
      const Json j = read_json_file(opt->config);
      config =
          generator_config_from_json(j.contains("generator") ? j["generator"] : j, opt->config);
    }
    // --set generator.KEY=VALUE, read by the bench's parser (the same errors as bench --set)
    BenchConfig bench;
    bench.generator = config;
    for (const std::string& setting : opt->settings) {
      if (setting.rfind("generator.", 0) != 0)
        throw Error("--set \"" + setting + "\": laxray scene takes generator.KEY=VALUE only");
      apply_bench_setting(bench, setting, "--set");
    }
    config = bench.generator;
    config.occluders = opt->occluders;
    const Scene scene = generate_scene(config, opt->seed);
    write_scene_file(scene, opt->out);
    const FloorCrowding crowd = floor_crowding(scene);
    std::string stacks;
    if (config.stacked)
      stacks = ", " + std::to_string(crowd.stacked) + " on others, stacks of up to " +
               std::to_string(crowd.max_level + 1);
    std::printf("wrote %s: %zu objects (target = object %d%s)\n", opt->out.c_str(),
                scene.model.object_count(), scene.model.target, stacks.c_str());
  };
}

}  // namespace laxray::cli
