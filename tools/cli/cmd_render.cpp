// laxray render: depth, segmentation and colour images of a scene, plus render.json.
#include <cstdio>
#include <memory>

#include "laxray/engine/renderer.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/io/image_io.hpp"
#include "laxray/io/scene_io.hpp"
#include "laxray/tools/cli/commands.hpp"

namespace laxray::cli {

Run add_render_command(CLI::App& app) {
  struct Options {
    std::string scene, out;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("render", "render depth.png, seg.png, rgb.png, render.json");
  sub->add_option("scene", opt->scene, "scene file")->required();
  sub->add_option("--out", opt->out, "output folder")->required();
  return [opt] {
    const Scene scene = read_scene_file(opt->scene);
    ensure_output_dir(opt->out);
    Renderer renderer(scene.model);
    renderer.set_state(scene.state);
    Frame frame;
    renderer.render(frame, true);
    const double visible = target_visible_fraction(scene.model, scene.state, frame);
    std::vector<uint8_t> rgb;
    colorize(scene.model, frame, rgb);
    write_depth_png(opt->out + "/depth.png", frame.depth, frame.width, frame.height);
    write_png8(opt->out + "/seg.png", {frame.width, frame.height, 1, frame.seg});
    write_png8(opt->out + "/rgb.png", {frame.width, frame.height, 3, rgb});
    const Json info{
        {"scene", opt->scene},
        {"width", frame.width},
        {"height", frame.height},
        {"camera", camera_to_json(scene.model.camera)},
        {"target_object", scene.model.target},
        {"target_visible_fraction", visible},
        {"target_alone_pixels", target_alone_pixels(scene.model, scene.state)},
        {"segmentation_ids",
         {{"background", kSegBackground}, {"shelf", kSegShelf}, {"object_base", kSegObjectBase}}},
        {"depth_png", "uint16 millimetres, 0 = no return"}};
    write_file_atomic(opt->out + "/render.json", info.dump(2) + "\n");
    std::printf("rendered %dx%d, target visible fraction %.4f -> %s\n", frame.width, frame.height,
                visible, opt->out.c_str());
  };
}

}  // namespace laxray::cli
