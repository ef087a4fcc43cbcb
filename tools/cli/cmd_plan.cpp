// laxray plan: one push from a real (or rendered) RGB-D frame, for a robot loop.
#include <cstdio>
#include <memory>

#include "laxray/io/atomic_file.hpp"
#include "laxray/io/image_io.hpp"
#include "laxray/tools/cli/commands.hpp"
#include "laxray/tools/plan.hpp"

namespace laxray::cli {

Run add_plan_command(CLI::App& app) {
  auto rq = std::make_shared<PlanRequest>();
  auto out = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand(
      "plan",
      "decide one push from a depth image (+ colour), a set-up file and the policy's state file");
  sub->add_option("--setup", rq->setup, "set-up JSON (laxray.setup/1: camera, shelf, target, ...)")
      ->required();
  sub->add_option("--depth", rq->depth, "16-bit depth PNG in millimetres, 0 = missing")->required();
  sub->add_option("--color", rq->color, "colour PNG (the target is found by its HSV colour)");
  sub->add_option("--labels", rq->labels,
                  "segmentation PNG (0 background, 1 shelf, >= 2 objects) instead of the depth "
                  "edge detector");
  sub->add_option("--target-label", rq->target_label, "with --labels: the target's id");
  sub->add_option("--policy", rq->policy,
                  "a policy `laxray policies` lists (der with --horizon, or derN)")
      ->required();
  sub->add_option("--horizon", rq->horizon, "DER-n horizon n (with --policy der)");
  sub->add_option("--state", rq->state,
                  "the policy's state file: read if it exists, then updated (one per search)")
      ->required();
  sub->add_option("--out", *out, "output folder: plan.json, plan.png, labels.png, target_mask.png")
      ->required();
  return [rq, out] {
    const PlanOutcome r = run_plan(*rq);
    ensure_output_dir(*out);
    write_png8(*out + "/plan.png", r.picture);
    write_png8(*out + "/labels.png", r.labels);
    write_png8(*out + "/target_mask.png", r.target_mask);
    write_file_atomic(*out + "/plan.json", r.plan.dump(2) + "\n");
    if (r.write_state) write_file_atomic(rq->state, r.state.dump(1) + "\n");
    std::printf("%s\n", r.summary.c_str());
  };
}

}  // namespace laxray::cli
