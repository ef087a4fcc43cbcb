// The success-rate gate's report as Markdown and as one line (bench_compare.hpp).
#include <algorithm>
#include <cstdio>
#include <string>

#include "laxray/bench/bench_compare.hpp"
#include "laxray/bench/bench_stats.hpp"

namespace laxray {

namespace {

std::string format(const char* fmt, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, x);
  return buf;
}
std::string pct(double rate) {
  return format("%.1f%%", 100 * rate);
}
std::string pts(double points) {
  return format("%+.1f", points);
}
std::string pval(double p) {
  return p < 1e-4 ? format("%.1e", p) : format("%.4f", p);
}
std::string opt_pts(const Json& j) {
  return j.is_null() ? "–" : format("%.1f", j.get<double>());
}
std::string opt_int(const Json& j) {
  return j.is_null() ? "> 10^7" : std::to_string(j.get<long>());
}

std::string verdict_cell(const std::string& v) {
  return v == "no significant change" ? v : "**" + v + "**";
}

std::string steps_cell(const Json& s) {
  if (s["difference_mean"].is_null()) return "–";
  return format("%+.2f", s["difference_mean"].get<double>()) + " (" +
         std::to_string(s["more"].get<long>()) + " more / " +
         std::to_string(s["fewer"].get<long>()) + " fewer, p " + pval(s["p_value"].get<double>()) +
         ")";
}

std::string value_text(const Json& v) {
  if (v.is_null()) return "(absent)";
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  for (char& ch : s)
    if (ch == '|') ch = '/';
  return "`" + s + "`";
}

// the Δ column: the paired difference and its interval, in points
std::string diff_cell(const Json& b) {
  const Json& ci = b["difference_ci"];
  return pts(b["difference_points"].get<double>()) + " [" + pts(ci[0].get<double>()) + ", " +
         pts(ci[1].get<double>()) + "]";
}

}  // namespace

std::string compare_markdown(const Json& r) {
  const bool regressed = r["regressed"].get<bool>();
  const double level = 100 * r["interval_level"].get<double>();
  std::string md =
      "## laxray compare: " + std::string(regressed ? "**regressed**" : "no regression") + "\n\n";
  const Json &base = r["baseline"], &cand = r["candidate"];
  long pairs = 0;
  for (const Json& p : r["policies"]) pairs += p["pairs"].get<long>();
  md += "Baseline `" + base["source"].get<std::string>() + "` (laxray " +
        base["version"].get<std::string>() + ", " + base["machine"].get<std::string>() +
        ") against candidate `" + cand["source"].get<std::string>() + "` (laxray " +
        cand["version"].get<std::string>() + ", " + cand["machine"].get<std::string>() +
        "): " + std::to_string(pairs) + " rollouts paired by scene; exact McNemar tests, α = " +
        format("%g", r["alpha"].get<double>()) + " with Holm's adjustment over the " +
        std::to_string(r["policies"].size()) + " policies (the gate) and, apart, over the " +
        std::to_string(r["cells"].size()) + " cells; " + format("%g", level) +
        " % Bonett–Price intervals of the paired difference";
  if (!r["margin"].is_null())
    md += "; non-inferiority margin " + format("%g", r["margin"].get<double>()) + " points";
  md += r["gate_cells"].get<bool>() ? "; cells gate too.\n\n" : ".\n\n";

  if (regressed) {
    md += "**Regressions:**\n\n";
    for (const Json& why : r["reasons"]) md += "- " + why.get<std::string>() + "\n";
    md += "\n";
  }

  // the change under test: what differs between the two files besides the rollouts
  const Json& changes = r["changes"];
  if (changes.empty()) {
    md += "Nothing differs in configuration or machine (an identical rerun).\n\n";
  } else {
    md +=
        "The change under test (the scenes and the task are the same):\n\n| key | baseline | "
        "candidate |\n|---|---|---|\n";
    for (const Json& c : changes)
      md += "| " + c["key"].get<std::string>() + " | " + value_text(c["baseline"]) + " | " +
            value_text(c["candidate"]) + " |\n";
    md += "\n";
  }

  md +=
      "### Per policy, every cell pooled (the gate)\n\n"
      "| Policy | Baseline | Candidate | Δ points [" +
      format("%g", level) +
      " % CI] | lost / gained | p | Holm p | Δ pushes, both solved | Verdict | Smallest "
      "detectable drop |\n|---|---:|---:|---:|---:|---:|---:|---|---|---:|\n";
  for (const Json& p : r["policies"]) {
    std::string verdict = verdict_cell(p["verdict"].get<std::string>());
    if (p.contains("within_margin") && !p["within_margin"].get<bool>())
      verdict += ", **over the margin**";
    md += "| " + policy_display_name(p["policy"].get<std::string>()) + " | " +
          pct(p["baseline_rate"].get<double>()) + " | " + pct(p["candidate_rate"].get<double>()) +
          " | " + diff_cell(p) + " | " + std::to_string(p["b"].get<long>()) + " / " +
          std::to_string(p["c"].get<long>()) + " | " + pval(p["p_value"].get<double>()) + " | " +
          pval(p["p_holm"].get<double>()) + " | " + steps_cell(p["steps"]) + " | " + verdict +
          " | " + opt_pts(p["power"]["min_detectable_drop_points"]) + " |\n";
  }

  // power: what a "no significant change" can and cannot say
  if (!r["policies"].empty()) {
    const Json& pw = r["policies"][0]["power"];
    md +=
        "\n**Power.** A \"no significant change\" is not \"no change\": the last column is the "
        "smallest drop in points that the policy's pooled test finds with " +
        format("%.0f", 100 * pw["power"].get<double>()) +
        " % power at its pairs, its observed discordance and α / " +
        std::to_string(r["policies"].size()) + " = " + format("%.4g", pw["alpha"].get<double>()) +
        " (Holm's first step; – where no drop is found). To find a drop of " +
        format("%g", pw["planned_drop_points"].get<double>()) +
        " points with that power:\n\n| Policy | discordance | scenes per cell, pooled test | "
        "scenes for one cell's test (α / " +
        std::to_string(r["cells"].size()) + ") |\n|---|---:|---:|---:|\n";
    for (const Json& p : r["policies"]) {
      const Json& w = p["power"];
      md += "| " + policy_display_name(p["policy"].get<std::string>()) + " | " +
            pct(w["discordance"].get<double>()) + " | " + opt_int(w["scenes_per_cell"]) + " | " +
            opt_int(w["scenes_per_cell_test"]) + " |\n";
    }
  }

  md += "\n### Per cell (Holm over the cells; " +
        std::string(r["gate_cells"].get<bool>() ? "these gate too" : "reported, not gating") +
        ")\n\n<details><summary>" + std::to_string(r["cells"].size()) +
        " cells</summary>\n\n| Policy | Occl. | Baseline | Candidate | Δ points | lost / gained | "
        "p | Holm p | Verdict |\n|---|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const Json& c : r["cells"])
    md += "| " + policy_display_name(c["policy"].get<std::string>()) + " | " +
          std::to_string(c["occluders"].get<int>()) + " | " +
          pct(c["baseline_rate"].get<double>()) + " | " + pct(c["candidate_rate"].get<double>()) +
          " | " + diff_cell(c) + " | " + std::to_string(c["b"].get<long>()) + " / " +
          std::to_string(c["c"].get<long>()) + " | " + pval(c["p_value"].get<double>()) + " | " +
          pval(c["p_holm"].get<double>()) + " | " + verdict_cell(c["verdict"].get<std::string>()) +
          " |\n";
  md += "\n</details>\n";

  const Json& un = r["unpaired"];
  if (!un["policies_only_in_baseline"].empty() || !un["policies_only_in_candidate"].empty()) {
    md += "\n**Not compared** (in one file only):";
    if (!un["policies_only_in_baseline"].empty())
      md += " baseline only: " + un["policies_only_in_baseline"].dump() + ".";
    if (!un["policies_only_in_candidate"].empty())
      md += " candidate only: " + un["policies_only_in_candidate"].dump() + ".";
    md += "\n";
  }
  return md;
}

std::string compare_summary_line(const Json& r) {
  const size_t k = r["policies"].size();
  std::string line = "compare: ";
  if (r["regressed"].get<bool>()) {
    line += "REGRESSED: ";
    bool first = true;
    for (const Json& why : r["reasons"]) {
      line += (first ? "" : "; ") + why.get<std::string>();
      first = false;
    }
  } else {
    double lo = 1e9, hi = -1;
    long pairs = 0;
    for (const Json& p : r["policies"]) {
      pairs += p["pairs"].get<long>();
      const Json& m = p["power"]["min_detectable_drop_points"];
      const double v = m.is_null() ? 100.0 : m.get<double>();
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    line +=
        "no regression in " + std::to_string(k) + " policies (" + std::to_string(pairs) + " pairs";
    if (k > 0)
      line +=
          "; smallest detectable drop " + format("%.1f", lo) +
          (format("%.1f", hi) != format("%.1f", lo) ? "-" + format("%.1f", hi) : std::string()) +
          " points";
    line += ")";
  }
  const Json& un = r["unpaired"];
  const size_t unpaired =
      un["policies_only_in_baseline"].size() + un["policies_only_in_candidate"].size();
  if (unpaired > 0) line += "; " + std::to_string(unpaired) + " policies in one file only";
  return line;
}

}  // namespace laxray
