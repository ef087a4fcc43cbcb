// laxray dataset: the learned perception's training, validation and test tuples.
#include <chrono>
#include <cstdio>
#include <memory>

#include "laxray/tools/cli/commands.hpp"
#include "laxray/tools/dataset.hpp"

namespace laxray::cli {

Run add_dataset_command(CLI::App& app) {
  struct Options {
    DatasetConfig config = default_dataset_config();
    std::string out;
    int test_scenes = -1;
    bool quiet = false, stacked = false;
    std::string family = "paper";
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "dataset", "perception dataset: depth, target mask and oracle distributions (npy)");
  sub->add_option("--scenes", opt->config.scenes, "train + validation scenes (4:1)")->required();
  sub->add_option("--test-scenes", opt->test_scenes,
                  "held-out-shape test scenes (default: scenes / 3)");
  sub->add_option("--out", opt->out, "output folder")->required();
  sub->add_option("--seed", opt->config.seed, "base seed");
  sub->add_option("--views", opt->config.views, "camera poses per scene");
  sub->add_option("--predicted", opt->config.predicted,
                  "predicted-observation tuples (after 1-2 random pushes) per view");
  sub->add_option("--size", opt->config.net_width, "network input width = height (pixels)");
  sub->add_option("--threads", opt->config.threads, "worker threads (0 = all cores)");
  sub->add_option("--family", opt->family,
                  "training occluders: paper (cuboids, cylinders; test: other sizes and "
                  "pentagons) or random_footprints (random convex and non-convex extrusions; "
                  "test: Table I's occluders)");
  sub->add_flag("--stacked", opt->stacked,
                "stacked shelves: the generators' stacked family, cameras around the stacked "
                "camera, 5-15 occluders (tools/dataset.hpp, make_dataset_stacked)");
  sub->add_flag("--quiet", opt->quiet, "no progress lines");
  return [opt] {
    DatasetConfig& c = opt->config;
    {
      // the family fixes the generators; the counts and sizes given on the command line stay
      const DatasetConfig f = dataset_config_for_family(opt->family, "--family");
      c.family = f.family;
      c.test_family = f.test_family;
      c.test_generator = f.test_generator;
    }
    if (opt->stacked) make_dataset_stacked(c);
    c.net_height = c.net_width;
    c.test_scenes = opt->test_scenes >= 0 ? opt->test_scenes : c.scenes / 3;
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [t0] {
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    int last_percent = -1;
    write_dataset(c, opt->out, [&](int done, int total) {
      const int percent = 100 * done / total;
      if (opt->quiet || percent / 5 == last_percent / 5) return;
      last_percent = percent;
      const double s = elapsed();
      std::fprintf(stderr, "dataset: %d/%d scenes (%d%%), %.0f s, %.0f s left\n", done, total,
                   percent, s, done > 0 ? s * (total - done) / done : 0.0);
    });
    std::printf("dataset: %d train+val and %d test scenes x %d views in %.1f s -> %s\n", c.scenes,
                c.test_scenes, c.views, elapsed(), opt->out.c_str());
  };
}

}  // namespace laxray::cli
