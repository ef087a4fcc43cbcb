// The bench's option tables (bench_options.hpp).
#include "laxray/bench/bench_options.hpp"

#include <climits>

#include "laxray/perception/occupancy.hpp"

namespace laxray {

namespace {

using B = BenchConfig;

OptionTable<B> top_level() {
  OptionTable<B> t;
  t.integer("scenes", &B::scenes, closed(1, INT_MAX), "scenes per occluder count")
      .seed("seed", &B::seed, "base seed: scene k of n occluders is stream_key(seed, {n, k})")
      .integer("max_actions", &B::max_actions, closed(0, 1000000), "pushes before a rollout fails")
      .real("reveal", &B::reveal, open_closed(0, 1),
            "visible fraction of the target that counts as revealed")
      .choice("perception", &B::perception, {"oracle", "fcn"},
              "the exact oracle or the learned FCN (fcn_model)")
      .text("fcn_model", &B::fcn_model, "ONNX model of perception fcn (its card beside it)");
  return t;
}

OptionTable<B> oracle() {
  OptionTable<B> t;
  t.include(&B::pose_grid, pose_grid_table()).include(&B::occupancy, occupancy_option_table());
  return t;
}

OptionTable<B> candidates() {
  return OptionTable<B>::of(&B::candidates, candidate_option_table());
}

OptionTable<B> der() {
  OptionTable<B> t;
  t.include(&B::der, der_option_table())
      .choice("prediction", &B::der_prediction, {"image", "simulator"},
              "DER-n's next observation: the paper's image prediction, or the true one (a "
              "privileged ablation)");
  return t;
}

OptionTable<B> unveil() {
  return OptionTable<B>::of(&B::unveil, unveil_option_table());
}

OptionTable<B> belief() {
  OptionTable<B> t;
  t.include(&B::belief, belief_option_table())
      .choice("source", &B::belief_source, {"observation", "simulator"},
              "belief's samples: drawn from the observation, or the true layout (a privileged "
              "ablation)");
  return t;
}

OptionTable<B> random() {
  return OptionTable<B>::of(&B::random, random_option_table());
}

OptionTable<B> history() {
  return OptionTable<B>::of(&B::history, history_option_table());
}

OptionTable<B> gupta() {
  return OptionTable<B>::of(&B::gupta, gupta_option_table());
}

OptionTable<B> perception_error() {
  return OptionTable<B>::of(&B::perception_error, perception_error_option_table());
}

OptionTable<B> optimal() {
  OptionTable<B> t;
  t.flag("half_steps", &B::optimal_half_steps,
         "the search's pushes include half the way to contact")
      .integer("max_states", &B::optimal_max_states, closed(1, INT_MAX),
               "states expanded before the search gives up (a lower bound then)")
      .integer("beam_width", &B::optimal_beam_width, closed(0, INT_MAX),
               "states kept per depth (0: all)");
  return t;
}

}  // namespace

const std::vector<BenchSection>& bench_sections() {
  static const OptionTable<B> tables[] = {top_level(), oracle(),  candidates(),      history(),
                                          der(),       unveil(),  belief(),          random(),
                                          gupta(),     optimal(), perception_error()};
  static const std::vector<BenchSection> sections = {
      {"", "the protocol", &tables[0]},
      {"oracle", "the exact perception's pose grid and tolerance", &tables[1]},
      {"candidates", "candidate pushes, every policy's", &tables[2]},
      {"history", "how P'_t is kept, every policy's that keeps it", &tables[3]},
      {"der", "DER-n's variant", &tables[4]},
      {"unveil", "Unveil (docs/unveil.md)", &tables[5]},
      {"belief", "belief (docs/belief.md); run only when listed", &tables[6]},
      {"random", "the random baseline's picks; run only when listed", &tables[7]},
      {"gupta", "Gupta-2013's occupancy reading; written only when it runs", &tables[8]},
      {"optimal", "the optimum's search (docs/optimum.md); run only when listed", &tables[9]},
      {"perception_error",
       "controlled errors on P_t (perception/perception_error.hpp); written only when its kind is "
       "not none",
       &tables[10]}};
  return sections;
}

const BenchSection& bench_section(const std::string& name, const std::string& path) {
  std::string known;
  for (const BenchSection& s : bench_sections()) {
    if (s.name == name) return s;
    if (!s.name.empty()) known += (known.empty() ? "" : ", ") + s.name;
  }
  throw Error(path + ": unknown section \"" + name + "\" (" + known + ")");
}

}  // namespace laxray
