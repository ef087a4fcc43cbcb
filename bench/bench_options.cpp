// The bench's option tables (bench_options.hpp).
#include "laxray/bench/bench_options.hpp"

#include <algorithm>
#include <climits>
#include <deque>

#include "laxray/engine/generator.hpp"
#include "laxray/io/config_json.hpp"
#include "laxray/perception/occupancy.hpp"
#include "laxray/policies/option_sections.hpp"
#include "laxray/policies/policy_der.hpp"

namespace laxray {

namespace {

using B = BenchConfig;

// the readings of how Table I counts steps (step_counting.hpp), as top-level keys
OptionTable<StepCounting> step_counting_table() {
  using S = StepCounting;
  OptionTable<S> t;
  t.flag("count_final_observation", &S::final_observation,
         "the observation that ends a rollout counts as a step too (false: a step is a push)")
      .flag("count_futile_pushes", &S::futile_pushes,
            "a push that moved nothing counts as a step (true: every executed push does)")
      .choice(
          "threshold_check", &S::threshold,
          {{"after_push", S::Threshold::kAfterPush}, {"before_push", S::Threshold::kBeforePush}},
          "the reveal test on each push's new observation, the last allowed push's included, "
          "or only on those a decision is made on (a reveal by the budget's last push fails)");
  return t;
}

OptionTable<B> top_level() {
  // an occluder count is a scene's: the generator's row holds its range
  const OptionRange occluders =
      generator_option_table().row("occluders", "generator", "generator").spec.range;
  OptionTable<B> t;
  t.integers("occluders", &B::occluders, occluders, "occluder counts, `scenes` scenes of each")
      .integer("scenes", &B::scenes, closed(1, INT_MAX), "scenes per occluder count")
      .seed("seed", &B::seed, "base seed: scene k of n occluders is stream_key(seed, {n, k})")
      .integer("max_actions", &B::max_actions, closed(0, 1000000), "pushes before a rollout fails")
      .real("reveal", &B::reveal, open_closed(0, 1),
            "visible fraction of the target that counts as revealed")
      .include(&B::counting, step_counting_table())
      .choice("perception", &B::perception, {"oracle", "fcn"},
              "the exact oracle or the learned FCN (fcn_model)")
      .text("fcn_model", &B::fcn_model, "ONNX model of perception fcn (its card beside it)")
      .integers("horizons", &B::horizons, closed(1, kMaxDerHorizon),
                "DER sweep: adds der<h> to the policies for each h");
  return t;
}

OptionTable<B> oracle() {
  OptionTable<B> t;
  t.include(&B::pose_grid, pose_grid_table()).include(&B::occupancy, occupancy_option_table());
  return t;
}

// the bench's own rows of a registry section: the privileged ablations it plugs in
void add_bench_rows(const std::string& section, OptionTable<B>& t) {
  if (section == "der")
    t.choice("prediction", &B::der_prediction, {"image", "simulator"},
             "DER-n's next observation: the paper's image prediction, or the true one (a "
             "privileged ablation)");
  if (section == "belief")
    t.choice("source", &B::belief_source, {"observation", "simulator"},
             "belief's samples: drawn from the observation, or the true layout (a privileged "
             "ablation)");
}

// a registry section over BenchConfig: its table through `policy` (or `optimal`), written when
// the registry says
BenchSection registry_section(const OptionSection& s, std::deque<OptionTable<B>>& tables) {
  OptionTable<B>& t = tables.emplace_back();
  if (s.table) t.include(&B::policy, *s.table);
  if (s.optimal) t.include(&B::optimal, *s.optimal);
  add_bench_rows(s.name, t);
  auto written = [s](const B& c) {
    return s.always_written || std::any_of(c.policies.begin(), c.policies.end(),
                                           [&](const std::string& p) { return s.read_by(p); });
  };
  return {s.name, s.doc, &t, written, "", nullptr, nullptr};
}

}  // namespace

const std::vector<BenchSection>& bench_sections() {
  // the tables outlive the sections that point at them (a deque never moves its elements)
  static std::deque<OptionTable<B>> tables;
  static const std::vector<BenchSection> sections = [] {
    auto always = [](const B&) { return true; };
    std::vector<BenchSection> out = {
        {"", "the protocol", &tables.emplace_back(top_level()), always,
         "Also: `policies` (`laxray policies`), `shard`, `generator`, `noise` and the sections "
         "below.",
         nullptr, nullptr},
        {"oracle", "the exact perception's pose grid and tolerance", &tables.emplace_back(oracle()),
         always, "", nullptr, nullptr}};
    for (const OptionSection& s : option_sections()) out.push_back(registry_section(s, tables));
    out.push_back(
        {"perception_error",
         "controlled errors on P_t (perception/perception_error.hpp); written only when its kind "
         "is not none",
         &tables.emplace_back(
             OptionTable<B>::of(&B::perception_error, perception_error_option_table())),
         [](const B& c) { return c.perception_error.enabled(); }, "", nullptr, nullptr});
    // the simulator's configurations: their JSON holds more than their tables (io/config_json)
    out.push_back(
        {"generator", "the scenes (engine/generator.hpp)",
         &tables.emplace_back(OptionTable<B>::of(&B::generator, generator_option_table())), always,
         "Also `shelf` and `camera` (objects, io/scene_io.hpp).",
         [](B& c, const Json& j, const std::string& path) {
           apply_generator_config_json(c.generator, j, path);
         },
         [](const B& c) {
           Json gen = generator_config_to_json(c.generator);
           gen.erase("occluders");  // set per scene from "occluders"
           return gen;
         }});
    out.push_back(
        {"noise", "the sensor model (engine/noise.hpp, docs/noise.md)",
         &tables.emplace_back(OptionTable<B>::of(&B::noise, noise_option_table())),
         [](const B& c) { return c.noise.enabled(); },
         "A noise file's keys; its `format`, `description` and `comment` are the file's own.",
         [](B& c, const Json& j, const std::string& path) {
           apply_noise_model_json(c.noise, j, path);
         },
         [](const B& c) { return noise_model_to_json(c.noise); }});
    return out;
  }();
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

const OptionSpec& protocol_spec(const std::string& key, const std::string& path) {
  return bench_section("", path).table->row(key, path, "bench").spec;
}

}  // namespace laxray
