// laxray push: apply one lateral push to a scene file.
#include <cmath>
#include <cstdio>
#include <memory>

#include "laxray/base/error.hpp"
#include "laxray/engine/push.hpp"
#include "laxray/io/scene_io.hpp"
#include "laxray/tools/cli/commands.hpp"

namespace laxray::cli {

Run add_push_command(CLI::App& app) {
  struct Options {
    std::string scene, out;
    int object = -1;
    double distance = 0;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("push", "push one object along the shelf's x axis");
  sub->add_option("scene", opt->scene, "scene file")->required();
  sub->add_option("--object", opt->object, "object index in the scene file")->required();
  sub->add_option("--distance", opt->distance, "signed distance along x (m)")->required();
  sub->add_option("-o,--out", opt->out, "output scene file")->required();
  return [opt] {
    Scene scene = read_scene_file(opt->scene);
    if (!std::isfinite(opt->distance)) throw Error("--distance must be finite");
    const PushResult r = push_lateral(scene.model, scene.state, opt->object, opt->distance);
    write_scene_file(scene, opt->out);
    const char* stop = push_stop_name(r.stop);
    std::printf("moved %.6f m (requested %.6f, stop: %s, objects moved: %zu)\n",
                std::copysign(r.moved, opt->distance), opt->distance, stop, r.carried.size());
  };
}

}  // namespace laxray::cli
