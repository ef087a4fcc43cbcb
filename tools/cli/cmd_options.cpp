// laxray options / laxray policies: every option key and every policy, from the tables the
// parsers read (base/options.hpp, policies/registry.cpp). docs/options.md and docs/policies.md
// are this output; a test compares them.
#include <cstdio>
#include <memory>
#include <string>

#include "laxray/bench/bench_options.hpp"
#include "laxray/engine/generator.hpp"
#include "laxray/engine/noise.hpp"
#include "laxray/policies/policy.hpp"
#include "laxray/tools/cli/commands.hpp"

namespace laxray::cli {

namespace {

std::string table_markdown(const std::vector<OptionDoc>& rows) {
  std::string s = "| key | default | allowed | meaning |\n|---|---|---|---|\n";
  for (const OptionDoc& r : rows)
    s += "| `" + r.key + "` | " + r.default_value + " | " + r.allowed + " | " + r.doc + " |\n";
  return s;
}

std::string options_markdown() {
  std::string s =
      "# Options\n\n"
      "Every option a scenario file, `laxray bench --set section.key=value`, `laxray rollout "
      "--set` and Python (`laxray.bench(..., belief={...})`, `laxray.Policy(\"belief\", "
      "samples=16)`) accept. This page is the output of `laxray options`, generated from the "
      "option tables the parsers read (base/options.hpp); a test compares the two. Adding an "
      "option: docs/architecture.md.\n";
  for (const BenchSection& sec : bench_sections()) {
    if (sec.name.empty()) {
      s += "\n## The protocol (a scenario file's top level)\n\nAlso: `policies` (`laxray "
           "policies`), `occluders`, `horizons`, `shard`, `generator`, `noise` and the sections "
           "below.\n\n";
    } else {
      s += "\n## `" + sec.name + "`: " + sec.doc + "\n\n";
    }
    s += table_markdown(sec.table->docs(BenchConfig{}));
  }
  s += "\n## `generator`: the scenes (engine/generator.hpp)\n\nAlso `shelf` and `camera` "
       "(objects, io/scene_io.hpp).\n\n";
  s += table_markdown(generator_option_table().docs());
  s += "\n## `noise`: the sensor model (engine/noise.hpp, docs/noise.md)\n\nA noise file's "
       "keys; its `format`, `description` and `comment` are the file's own.\n\n";
  s += table_markdown(noise_option_table().docs());
  return s;
}

std::string policies_markdown() {
  std::string s =
      "# Policies\n\n"
      "The built-in policies, from their registry (policies/registry.cpp): what `laxray "
      "policies` prints and `laxray.policies()` lists. Each reads the `candidates` and `history` "
      "options and the sections named (docs/options.md); Python's `laxray.Policy(name, **options)` "
      "takes "
      "their keys.\n\n| policy | options | what it does |\n|---|---|---|\n";
  for (const PolicyInfo& p : built_in_policies()) {
    std::string sections = p.privileged ? "optimal" : "candidates, history";
    for (const std::string& sec : p.sections) sections += ", " + sec;
    s += "| `" + (p.name == "der" ? std::string("derN") : p.name) + "` | " + sections + " | " +
         p.summary + " |\n";
  }
  return s;
}

}  // namespace

Run add_options_command(CLI::App& app) {
  app.add_subcommand(
      "options", "every option key: default, allowed values, meaning (Markdown, docs/options.md)");
  return [] { std::fputs(options_markdown().c_str(), stdout); };
}

Run add_policies_command(CLI::App& app) {
  app.add_subcommand(
      "policies", "the built-in policies and their option sections (Markdown, docs/policies.md)");
  return [] { std::fputs(policies_markdown().c_str(), stdout); };
}

}  // namespace laxray::cli
