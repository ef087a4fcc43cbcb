// laxray eval-perception: IoU of the learned perception against the oracle on a dataset.
#include <cstdio>
#include <memory>

#include "laxray/base/error.hpp"
#include "laxray/bench/bench.hpp"
#include "laxray/bench/bench_result.hpp"
#include "laxray/io/atomic_file.hpp"
#include "laxray/tools/cli/commands.hpp"
#include "laxray/tools/perception_eval.hpp"

namespace laxray::cli {

Run add_eval_perception_command(CLI::App& app) {
  struct Options {
    PerceptionEvalOptions eval;
    std::string out = "results/perception.json";
  };
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand(
      "eval-perception", "IoU of the FCN against the oracle per split and aspect ratio");
  sub->add_option("--data", opt->eval.data, "`laxray dataset` folder")->required();
  sub->add_option("--model", opt->eval.model, "ONNX model (card beside it)");
  sub->add_option("--splits", opt->eval.splits, "splits to evaluate (default val,test)")
      ->delimiter(',');
  sub->add_option("--limit", opt->eval.limit, "tuples per split (default all)");
  sub->add_option("--threads", opt->eval.threads, "worker threads (0 = all cores)");
  sub->add_option("-o,--out", opt->out, "result JSON (default results/perception.json)");
  return [opt] {
    if (opt->eval.limit < 0) throw Error("--limit must be >= 0");
    check_output_path(opt->out, "-o");
    const Json result = evaluate_perception(opt->eval);
    write_file_atomic(opt->out, result.dump(2) + "\n");
    for (auto& [split, r] : result.at("splits").items())
      std::printf("%s: %ld tuples, IoU %.3f (own aspect ratio %.3f; hidden %.3f, seen %.3f)\n",
                  split.c_str(), r.at("count").get<long>(), r.at("iou").get<double>(),
                  r.at("iou_own_aspect_ratio").get<double>(),
                  r.at("iou_own_hidden_target").get<double>(),
                  r.at("iou_own_seen_target").get<double>());
    std::printf("network %.2f ms per observation -> %s\n",
                result.at("ms_per_observation_network").get<double>(), opt->out.c_str());
  };
}

}  // namespace laxray::cli
