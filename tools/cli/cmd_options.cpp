// laxray options / laxray policies: every option key and every policy, from the tables the
// parsers read (base/options.hpp, policies/registry.cpp). docs/options.md and docs/policies.md
// are this output; a test compares them.
#include <cstdio>
#include <memory>
#include <string>

#include "laxray/bench/bench_options.hpp"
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
  const BenchConfig defaults;
  for (const BenchSection& sec : bench_sections()) {
    s += sec.name.empty() ? "\n## The protocol (a scenario file's top level)\n\n"
                          : "\n## `" + sec.name + "`: " + sec.doc + "\n\n";
    if (!sec.note.empty()) s += sec.note + "\n\n";
    s += table_markdown(sec.table->docs(defaults));
  }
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
    std::string sections;
    for (const std::string& sec : p.sections) sections += (sections.empty() ? "" : ", ") + sec;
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
