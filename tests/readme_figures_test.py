#!/usr/bin/python3
"""The figures README.md quotes are the committed results': every cell of the big Table I
(the paper's rules against results/table1.json, our earlier protocol against
results/table1_ours.json, the steps, the Wilson intervals, the averages; the paper's rows against
the paper's Table I as scripts/figures.py holds it) and the headline numbers of the prose
(results/table1.json, belief_500, claims, ablations, push_diagnostics, optimality,
choice_worth, perception_sweep, protocol_fit). A README figure matches when it is the result
rounded to the figure's own decimals (a tie may round either way). Prints each mismatch with
the README line and the result's value and exits 1; stdlib only.

    readme_figures_test.py <source dir>
"""
import ast
import json
import os
import re
import sys
from decimal import ROUND_HALF_UP, Decimal

source = os.path.abspath(sys.argv[1])
readme_path = os.path.join(source, "README.md")
readme = open(readme_path, encoding="utf-8").read()
failures = []
checked = 0
_results = {}


def result(name):
    """results/<name>.json, read once."""
    if name not in _results:
        with open(os.path.join(source, "results", name + ".json"), encoding="utf-8") as f:
            _results[name] = json.load(f)
    return _results[name]


def line_of(pos):
    return readme.count("\n", 0, pos) + 1


def matches(text, value):
    """`text` (a README figure) is `value` rounded to text's decimals."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    return abs(float(text) - value) <= 0.5 * 10 ** -decimals + 1e-9


def check(pos, what, text, value, where):
    global checked
    checked += 1
    if not matches(text, value):
        failures.append(f"README.md:{line_of(pos)}: {what}: the README says {text}, "
                        f"{where} has {value:.6g}")


def check_exact(pos, what, text, value, where):
    global checked
    checked += 1
    if float(text) != value:
        failures.append(f"README.md:{line_of(pos)}: {what}: the README says {text}, "
                        f"{where} has {value}")


def half_up(x, decimals):
    return float(Decimal(repr(x)).quantize(Decimal(1).scaleb(-decimals), rounding=ROUND_HALF_UP))


# --- the paper's Table I, as scripts/figures.py holds it (its hollow markers) ---------------
def paper_table1():
    tree = ast.parse(open(os.path.join(source, "scripts", "figures.py"), encoding="utf-8").read())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == "PAPER_TABLE1" for t in node.targets):
            return ast.literal_eval(node.value)
    sys.exit("readme_figures: scripts/figures.py has no PAPER_TABLE1")


PAPER = paper_table1()


def cell(name, policy, occluders):
    for c in result(name)["cells"]:
        if c["policy"] == policy and c["occluders"] == occluders:
            return c
    sys.exit(f"readme_figures: results/{name}.json has no cell {policy}/{occluders}")


def average(name, policy):
    for a in result(name)["average"]:
        if a["policy"] == policy:
            return a
    sys.exit(f"readme_figures: results/{name}.json has no average for {policy}")


# --- the big table ----------------------------------------------------------------------------
COLUMNS = {"Scan": "scan", "Gupta-2013": "gupta", "M-DAR": "mdar", "DAR": "dar", "DER-1": "der1",
           "DER-2": "der2", "DER-3": "der3"}
header = re.search(r"^\| Occl\. \| \|(.*)\|\n", readme, re.M)
if not header:
    sys.exit("readme_figures: README.md has no Table I (a line starting '| Occl. | |')")
policies = [COLUMNS[h.strip()] for h in header.group(1).split("|")]
rows_seen = set()
occluders = None
pos = header.end()
for line in readme[header.end():].split("\n"):
    if not line.startswith("|"):
        break
    if re.match(r"^\|[-:| ]+\|$", line):
        pos += len(line) + 1
        continue
    fields = [f.strip() for f in line.strip().strip("|").split("|")]
    if fields[0]:
        occluders = fields[0]
    label, values = fields[1], fields[2:]
    rows_seen.add((occluders, label))
    if len(values) != len(policies):
        failures.append(f"README.md:{line_of(pos)}: Table I row has {len(values)} cells, "
                        f"not {len(policies)}")
        values = []
    avg = occluders == "Avg"
    n = None if avg else int(occluders)
    for policy, v in zip(policies, values):
        what = f"Table I {label}, {policy}, {occluders} occluders"
        if label == "paper's rules" or label == "our earlier protocol":
            name = "table1" if label == "paper's rules" else "table1_ours"
            where = f"results/{name}.json"
            m = re.fullmatch(r"(?:\*\*)?(\d+(?:\.\d+)?)%(?:\*\*)?(?: \[(\d+),(\d+)\])?", v)
            if not m:
                failures.append(f"README.md:{line_of(pos)}: {what}: cannot read {v!r}")
                continue
            c = average(name, policy) if avg else cell(name, policy, n)
            check(pos, what + " success", m.group(1), 100 * c["success_rate"], where)
            if m.group(2):
                for text, bound in zip(m.group(2, 3), c["success_ci95"]):
                    check(pos, what + " Wilson interval", text, 100 * bound, where)
        elif label == "paper":
            m = re.fullmatch(r"(\d+(?:\.\d+)?)%", v)
            if not m:
                failures.append(f"README.md:{line_of(pos)}: {what}: cannot read {v!r}")
                continue
            s = PAPER[policy]["success"]
            if avg:  # the paper prints its averages rounded half up (69.25 -> 69.3)
                decimals = len(m.group(1).split(".")[1]) if "." in m.group(1) else 0
                value = half_up(sum(s.values()) / len(s), decimals)
            else:
                value = s[n]
            check_exact(pos, what, m.group(1), value, "the paper's Table I (scripts/figures.py)")
        elif label == "steps: paper's rules / paper":
            m = re.fullmatch(r"(\d+\.\d+) / (\d+\.\d+)", v)
            if not m:
                failures.append(f"README.md:{line_of(pos)}: {what}: cannot read {v!r}")
                continue
            check(pos, what, m.group(1), cell("table1", policy, n)["steps_mean"],
                  "results/table1.json steps_mean")
            check_exact(pos, what + " (paper)", m.group(2), PAPER[policy]["steps"][n],
                        "the paper's Table I (scripts/figures.py)")
        else:
            failures.append(f"README.md:{line_of(pos)}: Table I row label {label!r} unknown")
    pos += len(line) + 1
for n in ("2", "4", "6", "8"):
    for label in ("paper's rules", "paper", "our earlier protocol", "steps: paper's rules / paper"):
        if (n, label) not in rows_seen:
            failures.append(f"README.md: Table I has no row '{label}' at {n} occluders")
for label in ("paper's rules", "paper", "our earlier protocol"):
    if ("Avg", label) not in rows_seen:
        failures.append(f"README.md: Table I has no Avg row '{label}'")


# --- the prose --------------------------------------------------------------------------------
def prose(pattern, *values):
    """`pattern` (a regex; a space matches any run of white space, so a phrase may wrap) must
    occur in the README once; its groups are compared, in order, with `values`: (value, where)
    pairs."""
    rx = re.compile(pattern.replace(" ", r"\s+"))
    found = list(rx.finditer(readme))
    if len(found) != 1:
        failures.append(f"README.md: the phrase /{pattern}/ occurs {len(found)} times, not once "
                        "(reworded? update tests/readme_figures_test.py)")
        return
    m = found[0]
    assert len(values) == len(m.groups()), pattern
    for i, (value, where) in enumerate(values, 1):
        excerpt = " ".join(m.group(0).split())[:60]
        check(m.start(i), f"'{excerpt}...'", m.group(i), value, where)


def pct(x):
    return 100 * x


T1 = "results/table1.json"
prose(r"`unveil` solves (\d+\.\d) % on average \((\d+) % at 8 occluders\)",
      (pct(average("table1", "unveil")["success_rate"]), T1),
      (pct(cell("table1", "unveil", 8)["success_rate"]), T1))
prose(r"`belief` \(\[docs/belief\.md\]\(docs/belief\.md\)\) (\d+\.\d) % \((\d+) % at 8\)",
      (pct(average("table1", "belief")["success_rate"]), T1),
      (pct(cell("table1", "belief", 8)["success_rate"]), T1))

B5 = "results/belief_500.json"
prose(r"belief solves (\d+\.\d) %, unveil (\d+\.\d) % and DAR (\d+\.\d) %",
      (pct(average("belief_500", "belief")["success_rate"]), B5),
      (pct(average("belief_500", "unveil")["success_rate"]), B5),
      (pct(average("belief_500", "dar")["success_rate"]), B5))


def paired_8(name, a, b):
    """Scenes at 8 occluders where a succeeded and b failed, and the reverse."""
    won = {}
    for r in result(name)["rollouts"]:
        if r["occluders"] == 8 and r["policy"] in (a, b):
            won.setdefault(r["scene"], {})[r["policy"]] = r["success"]
    both = [s for s in won.values() if len(s) == 2]
    return (sum(s[a] and not s[b] for s in both), sum(s[b] and not s[a] for s in both))


bu, ub = paired_8("belief_500", "belief", "unveil")
bd, db = paired_8("belief_500", "belief", "dar")
prose(r"At 8 occluders belief solves (\d+\.\d) % and beats both with p < 0\.01 \((\d+) / (\d+) "
      r"scenes against unveil, (\d+) / (\d+) against DAR\)",
      (pct(cell("belief_500", "belief", 8)["success_rate"]), B5), (bu, B5), (ub, B5), (bd, B5),
      (db, B5))

timing = result("table1")["timing"]
thread_seconds = {p["policy"]: p["rollout_seconds_mean"] * p["rollouts"]
                  for p in timing["per_policy"]}
prose(r"Wall time: (\d+\.\d) s on 2 threads for the (\d+) rollouts",
      (timing["wall_seconds"], T1 + " timing.wall_seconds"), (timing["rollouts_run"], T1))
prose(r"DER-3's 200 rollouts take (\d+\.\d) thread-seconds of it and belief's (\d+\.\d)\.",
      (thread_seconds["der3"], T1 + " timing.per_policy"),
      (thread_seconds["belief"], T1 + " timing.per_policy"))

prose(r"DER-1 at 6 occluders \d+ → (\d+) %",
      (pct(cell("table1_ours", "der1", 6)["success_rate"]), "results/table1_ours.json"))

# push diagnostics: sums over the 6- and 8-occluder cells of a policy
PD = "results/push_diagnostics.json"


def diag(protocol, policy, key):
    cells = [c for c in result("push_diagnostics")["protocols"][protocol]["cells"]
             if c["policy"] == policy and c["occluders"] in (6, 8)]
    if key.startswith("blocked."):
        return sum(c["blocked"][key[8:]] for c in cells)
    if key == "blocked":
        return sum(sum(c["blocked"].values()) for c in cells)
    return sum(c[key] for c in cells)


def dead_ends(protocol, policy):
    return 100 * diag(protocol, policy, "no_action") / diag(protocol, policy, "rollouts")


def moved_nothing(protocol, policy):
    return diag(protocol, policy, "blocked") + diag(protocol, policy, "repeats")


prose(r"at 6–8 occluders (\d+\.\d) % of DAR's rollouts, (\d+\.\d) % of DER-2's and (\d+\.\d) % of "
      r"Scan's \(our earlier protocol: (\d+\.\d) %, (\d+\.\d) %, (\d+\.\d) %\)",
      (dead_ends("paper", "dar"), PD), (dead_ends("paper", "der2"), PD),
      (dead_ends("paper", "scan"), PD), (dead_ends("ours", "dar"), PD),
      (dead_ends("ours", "der2"), PD), (dead_ends("ours", "scan"), PD))
prose(r"\(DAR (\d+) of (\d+); our protocol (\d+\.\d) %\)",
      (moved_nothing("paper", "dar"), PD), (diag("paper", "dar", "pushes"), PD),
      (100 * moved_nothing("ours", "dar") / diag("ours", "dar", "pushes"), PD))
prose(r"\(DAR (\d+) against (\d+)\): (\d+) % of the blocked pushes repeat",
      (diag("paper", "dar", "blocked"), PD), (diag("ours", "dar", "blocked"), PD),
      (100 * diag("paper", "dar", "repeats") / moved_nothing("paper", "dar"), PD))
prose(r"(\d+) of DAR's 400 rollouts at 6–8 occluders spend",
      (diag("paper", "dar", "budget_loops"), PD))
prose(r"by a wall \(DAR (\d+) of (\d+):",
      (diag("paper", "dar", "blocked.wall"), PD), (diag("paper", "dar", "blocked"), PD))
prose(r"seldom by a seen or unseen object \((\d+) and (\d+); Scan (\d+) and (\d+)\)",
      (diag("paper", "dar", "blocked.seen object"), PD),
      (diag("paper", "dar", "blocked.unseen object"), PD),
      (diag("paper", "scan", "blocked.seen object"), PD),
      (diag("paper", "scan", "blocked.unseen object"), PD))
prose(r"A chain carries the target in (\d+) of Scan's 400 rollouts at 6–8 occluders .*?, (\d+) of "
      r"DAR's\.",
      (diag("paper", "scan", "target_carried_rollouts"), PD),
      (diag("paper", "dar", "target_carried_rollouts"), PD))

table1_opt = next(p for p in result("optimality")["protocols"] if p["name"] == "table1")
paper_policies_8 = [pct(cell("table1", p, 8)["success_rate"]) for p in COLUMNS.values()]
prose(r"\((\d+\.\d+) pushes at 8 occluders\) where the paper's policies solve (\d+)–(\d+) % at 8",
      (table1_opt["optimum"]["8"]["mean_pushes"], "results/optimality.json"),
      (min(paper_policies_8), T1), (max(paper_policies_8), T1))

CW = "results/choice_worth.json"
cw = next(r for r in result("choice_worth")["rows"]
          if r["reading"] == "default" and r["policy"] == "dar")["over_random"]
agree = [a["mdar"] for a in result("choice_worth")["agreement"].values()]
prose(r"by (\d+\.\d) points \((\d+\.\d) % against (\d+\.\d) %\)",
      (pct(cw["diff"]), CW), (pct(cw["rate_b"]), CW), (pct(cw["rate_a"]), CW))
prose(r"M-DAR picks DAR's push at (\d+)–(\d+) % of the steps", (pct(min(agree)), CW),
      (pct(max(agree)), CW))

AB = "results/ablations.json"


def variant(name, contrast):
    return next(c for c in result("ablations")["variants"][name]["contrasts"]
                if c["id"] == contrast)


prose(r"`candidates\.baseline_cover_rule false`: DAR − Gupta-2013 \+(\d+\.\d)\)",
      (pct(variant("cover_dar_only", "dar_gupta")["variant"]), AB))
prose(r"`candidates\.distance masks`: DAR − Gupta-2013 moves by −(\d+\.\d), to −(\d+\.\d)\)",
      (-pct(variant("push_distance_masks", "dar_gupta")["change"]), AB),
      (-pct(variant("push_distance_masks", "dar_gupta")["variant"]), AB))

PS = "results/perception_sweep.json"
runs = [r for r in result("perception_sweep")["runs"] if r["kind"] != "none"]


def contrast(run, cid):
    return next(c["value"] for c in run["contrasts"] if c["id"] == cid)


missed_05 = next(r for r in runs if r["name"] == "missed_0.5")
prose(r"at IoU (\d\.\d+) down to (\d\.\d+)\.", (max(r["iou"] for r in runs), PS),
      (min(r["iou"] for r in runs), PS))
prose(r"At no level does DAR − M-DAR rise above \+(\d+\.\d) or DAR − Gupta-2013 above "
      r"\+(\d+\.\d)\.",
      (max(pct(contrast(r, "dar_mdar")) for r in runs), PS),
      (max(pct(contrast(r, "dar_gupta")) for r in runs), PS))
prose(r"\(−(\d+\.\d) at IoU (\d\.\d+)\): the minimum keeps every miss",
      (-pct(contrast(missed_05, "dar_mdar")), PS), (missed_05["iou"], PS))

PF = "results/protocol_fit.json"
fit = result("protocol_fit")
prose(r"every p ≤ (\d\.\d+) in a (\d+)-run", (max(r["p"] for r in fit["runs"]), PF),
      (len(fit["runs"]), PF))
prose(r"Its step means are fit \(p > 0\.05\) by (\d+) of the (\d+) runs",
      (sum(r["steps"]["p"] > 0.05 for r in fit["runs"]), PF), (len(fit["runs"]), PF))
paper_run = next(r for r in fit["runs"] if r["code"] == "")
prose(r"our mean steps are below its in (\d+) of (\d+) cells",
      (paper_run["steps"]["lower"], PF), (paper_run["steps"]["df"], PF))
prose(r"reproduces history \(\+(\d+\.\d)\), the\s+shape prior \(\+(\d+\.\d)\) and the occluder "
      r"trend, but χ² still gives p = (\d\.\d+) for the successes\s+and p = (\d\.\d+) for the steps",
      (pct(contrast(fit["fresh"], "dar_mdar")), PF), (pct(contrast(fit["fresh"], "dar_gupta")), PF),
      (fit["fresh"]["p"], PF), (fit["fresh"]["steps"]["p"], PF))

CL = "results/claims.json"
claims = {c["id"]: c for c in result("claims")["protocols"]["paper"]["claims"]}


def claim_test(cid, name):
    return next(t["diff"] for t in claims[cid]["tests"] if t["name"] == name)


prose(r"history \(DAR − M-DAR \+(\d+\.\d)\) and the shape prior \(DAR − Gupta-2013 "
      r"\+(\d+\.\d)\) are not reproduced, DER-2 is below DAR at 6–8 occluders "
      r"\(−(\d+\.\d), reversed\), success falls with occluders \(reproduced\), and Scan is "
      r"below DAR \(\+(\d+\.\d)\)",
      (pct(claim_test("history", "DAR vs M-DAR")), CL),
      (pct(claim_test("shape_prior", "DAR vs Gupta-2013")), CL),
      (-pct(claim_test("der2", "DER-2 vs DAR at 6,8 occluders")), CL),
      (pct(claim_test("scan", "DAR vs Scan")), CL))

for f in failures:
    print("readme_figures:", f)
if failures:
    print(f"readme_figures: {len(failures)} of {checked} README figures differ from the results")
    sys.exit(1)
print(f"readme_figures ok: {checked} README figures match the results")
