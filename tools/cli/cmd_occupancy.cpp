// laxray occupancy: the target occupancy distribution of a scene's observation.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "laxray/base/error.hpp"
#include "laxray/engine/observe.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/fcn_model_card.hpp"
#include "laxray/io/scene_io.hpp"
#include "laxray/perception/fcn_perception.hpp"
#include "laxray/privileged/reference_oracle.hpp"
#include "laxray/tools/cli/commands.hpp"
#include "laxray/tools/plot.hpp"

namespace laxray::cli {

namespace {

struct Options {
  std::string scene, out;
  bool reference = false;
  double tolerance = 0.005;
  std::string perception = "oracle", fcn_model = "models/fcn.onnx";
};

// occupancy.json: the distribution (P(x) and the 2D map as rows) and how it was computed
Json occupancy_json(const Options& opt, const SilhouetteCache& cache, const Occupancy& occ,
                    double seconds) {
  Json p2d = Json::array();
  for (int v = 0; v < occ.height; ++v)
    p2d.push_back(std::vector<double>(occ.p2d.begin() + static_cast<long>(v) * occ.width,
                                      occ.p2d.begin() + static_cast<long>(v + 1) * occ.width));
  const bool fcn = opt.perception == "fcn";
  return Json{
      {"scene", opt.scene},
      {"perception", opt.perception},
      {"oracle", fcn             ? "none"
                 : opt.reference ? "reference"
                                 : "fast"},
      {"depth_tolerance", opt.tolerance},
      {"grid", {{"nx", cache.grid().nx}, {"nz", cache.grid().nz}, {"nrot", cache.grid().nrot}}},
      {"width", occ.width},
      {"height", occ.height},
      {"total_poses", occ.total_poses},
      {"consistent_poses", occ.consistent_poses},
      {"entropy", occ.entropy},
      {"seconds", seconds},
      {"p1d", occ.p1d},
      {"p2d", p2d}};
}

}  // namespace

Run add_occupancy_command(CLI::App& app) {
  auto opt = std::make_shared<Options>();
  CLI::App* sub =
      app.add_subcommand("occupancy", "target occupancy distribution: occupancy.json + .png");
  sub->add_option("scene", opt->scene, "scene file")->required();
  sub->add_option("--out", opt->out, "output folder")->required();
  sub->add_flag("--reference", opt->reference,
                "use the slow reference oracle (renders every pose)");
  sub->add_option("--depth-tolerance", opt->tolerance, "depth agreement tolerance (m)");
  sub->add_option("--perception", opt->perception, "oracle | fcn (default oracle)");
  sub->add_option("--fcn-model", opt->fcn_model, "ONNX model for --perception fcn");
  return [opt] {
    const Scene scene = read_scene_file(opt->scene);
    if (!(opt->tolerance >= 0) || !std::isfinite(opt->tolerance))
      throw Error("--depth-tolerance must be a non-negative number");
    if (opt->perception != "oracle" && opt->perception != "fcn")
      throw Error("--perception must be oracle or fcn (got \"" + opt->perception + "\")");
    if (opt->perception == "fcn" && opt->reference)
      throw Error("--reference is the oracle's; it cannot be combined with --perception fcn");
    std::unique_ptr<FcnPerception> fcn;
    if (opt->perception == "fcn")
      fcn = std::make_unique<FcnPerception>(load_fcn_model(opt->fcn_model));
    ensure_output_dir(opt->out);
    Renderer renderer(scene.model);
    renderer.set_state(scene.state);
    Frame frame;
    renderer.render(frame);
    const Observation obs = make_observation(scene.model, frame);
    const SilhouetteCache cache(obs.camera, obs.shelf, obs.target, PoseGrid{});
    const OccupancyOptions options{opt->tolerance};
    const auto t0 = std::chrono::steady_clock::now();
    const Occupancy occ =
        fcn ? fcn->predict(obs)
        : opt->reference
            ? occupancy_from_poses(cache, reference_consistent_poses(scene, cache, options))
            : compute_occupancy(obs, cache, options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const Json out = occupancy_json(*opt, cache, occ, seconds);
    // the picture: depth with the 2D distribution overlaid, P(x) along the bottom
    Image8 picture = depth_to_image(frame.depth, frame.width, frame.height);
    overlay_heat(picture, occ.p2d);
    const Image8 strip = plot_strip(frame.width, 48, {occ.p1d}, {{255, 220, 0}});
    write_png8(opt->out + "/occupancy.png", stack_vertical({picture, strip}));
    write_file_atomic(opt->out + "/occupancy.json", out.dump() + "\n");
    if (fcn)
      std::printf("fcn (channel %g), entropy %.4f, %.3f ms -> %s\n",
                  fcn->model().aspect_ratios()[static_cast<size_t>(
                      fcn->model().channel_for(obs.target.height / obs.target.width))],
                  occ.entropy, 1e3 * seconds, opt->out.c_str());
    else
      std::printf("%d of %d poses consistent, entropy %.4f, %.3f ms -> %s\n", occ.consistent_poses,
                  occ.total_poses, occ.entropy, 1e3 * seconds, opt->out.c_str());
  };
}

}  // namespace laxray::cli
