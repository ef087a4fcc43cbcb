"""Figures of the committed results (run through scripts/figures).

Each figure is drawn from the result file it names in its caption, and skipped with a printed
note when that file is missing: no figure is ever drawn from numbers that were not measured.
Output: SVG and PNG into results/figures/ (deterministic bytes: fixed SVG ids, no dates).
"""
import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

# The paper's Table I (Huang et al., LAX-RAY, IROS 2021, §VI-B, Table I): success rate (%) and
# mean steps over successful rollouts, per policy and occluder count (50 scenes each).
PAPER_TABLE1 = {
    "scan": {"success": {2: 98, 4: 82, 6: 62, 8: 58}, "steps": {2: 1.53, 4: 3.24, 6: 3.06, 8: 3.59}},
    "gupta": {"success": {2: 97, 4: 88, 6: 71, 8: 46}, "steps": {2: 1.34, 4: 2.27, 6: 2.99, 8: 3.61}},
    "mdar": {"success": {2: 90, 4: 76, 6: 58, 8: 53}, "steps": {2: 1.37, 4: 2.13, 6: 2.58, 8: 2.44}},
    "dar": {"success": {2: 98, 4: 96, 6: 87, 8: 66}, "steps": {2: 1.36, 4: 2.33, 6: 2.79, 8: 3.40}},
    "der1": {"success": {2: 98, 4: 92, 6: 79, 8: 63}, "steps": {2: 1.36, 4: 2.37, 6: 3.04, 8: 3.13}},
    "der2": {"success": {2: 97, 4: 92, 6: 89, 8: 71}, "steps": {2: 1.80, 4: 2.57, 6: 3.32, 8: 3.94}},
    "der3": {"success": {2: 94, 4: 89, 6: 85, 8: 66}, "steps": {2: 1.99, 4: 3.21, 6: 3.82, 8: 4.08}},
}
PAPER_SOURCE = "hollow markers: the paper's Table I (LAX-RAY, IROS 2021, §VI-B)"

Z95 = 1.959963984540054
COLORS = {"scan": "#7f7f7f", "gupta": "#8c564b", "mdar": "#9467bd", "dar": "#1f77b4",
          "der1": "#2ca02c", "der2": "#ff7f0e", "der3": "#d62728"}
EXTRA_COLORS = ["#17becf", "#bcbd22", "#e377c2", "#393b79", "#637939"]


def display(policy):
    names = {"scan": "Scan", "gupta": "Gupta-2013", "mdar": "M-DAR", "dar": "DAR"}
    if policy in names:
        return names[policy]
    if policy.startswith("der") and policy[3:].isdigit():
        return "DER-" + policy[3:]
    return policy


def color(policy, index=0):
    return COLORS.get(policy, EXTRA_COLORS[index % len(EXTRA_COLORS)])


def wilson(successes, n, z=Z95):
    """Wilson score interval of a binomial proportion ([0, 1] for n = 0)."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    d = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, centre - half), min(1.0, centre + half)


class Figures:
    def __init__(self, results, out):
        self.results = results
        self.out = out
        self.made, self.skipped = [], []

    def path(self, name):
        return os.path.join(self.results, name)

    def load(self, name, what):
        """The JSON of results/NAME, or None (with a printed note) when it is missing."""
        p = self.path(name)
        if not os.path.exists(p):
            self.skip(what, f"{p} does not exist")
            return None
        with open(p) as f:
            return json.load(f)

    def skip(self, what, why):
        print(f"figures: skipped {what}: {why}")
        self.skipped.append(what)

    def save(self, fig, name, caption):
        # the caption (data file and command) is part of the picture
        fig.text(0.01, 0.005, caption, fontsize=7.5, color="#444", ha="left", va="bottom",
                 wrap=True)
        os.makedirs(self.out, exist_ok=True)
        for ext in ("svg", "png"):
            meta = {"Date": None} if ext == "svg" else {"Software": None}
            fig.savefig(os.path.join(self.out, f"{name}.{ext}"), dpi=110, metadata=meta)
        plt.close(fig)
        print(f"figures: wrote {self.out}/{name}.svg and .png")
        self.made.append(name)


def bench_cells(result):
    """{(policy, occluders): cell} of a laxray.bench/1 result."""
    return {(c["policy"], c["occluders"]): c for c in result["cells"]}


def table1_success(F, result, source, ours=None, ours_source=None):
    """Success per policy and occluder count under the paper's rules (results/table1.json), with
    our earlier protocol (results/table1_ours.json, when given) dashed beside it."""
    cfg = result["config"]
    policies, occluders = cfg["policies"], cfg["occluders"]
    cells = bench_cells(result)
    ours_cells = bench_cells(ours) if ours is not None else {}
    cols = 4
    rows = math.ceil(len(policies) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(12, 3.1 * rows + 0.6), sharex=True, sharey=True,
                             squeeze=False)
    for i, p in enumerate(policies):
        ax = axes[i // cols][i % cols]
        c = color(p, i)
        xs = [n for n in occluders if (p, n) in cells]
        rate = [100 * cells[(p, n)]["success_rate"] for n in xs]
        lo = [100 * cells[(p, n)]["success_ci95"][0] for n in xs]
        hi = [100 * cells[(p, n)]["success_ci95"][1] for n in xs]
        ax.fill_between(xs, lo, hi, color=c, alpha=0.2, linewidth=0,
                        label="paper's rules: Wilson 95 %")
        ax.plot(xs, rate, "o-", color=c, label="ours, the paper's rules")
        oxs = [n for n in occluders if (p, n) in ours_cells]
        if oxs:
            ax.plot(oxs, [100 * ours_cells[(p, n)]["success_rate"] for n in oxs], "s--",
                    color=c, alpha=0.55, ms=4, label="ours, our earlier protocol")
        if p in PAPER_TABLE1:
            px = [n for n in xs if n in PAPER_TABLE1[p]["success"]]
            ax.plot(px, [PAPER_TABLE1[p]["success"][n] for n in px], "o", mfc="none", mec="black",
                    mew=1.3, ms=8, label="paper")
        ax.set_title(display(p))
        ax.set_xticks(occluders)
        ax.set_ylim(0, 105)
        ax.grid(alpha=0.3)
        if i % cols == 0:
            ax.set_ylabel("success (%)")
        if i // cols == rows - 1 or i + cols >= len(policies):
            ax.set_xlabel("occluders")
            ax.xaxis.set_tick_params(labelbottom=True)
    for j in range(len(policies), rows * cols):
        axes[j // cols][j % cols].axis("off")
    handles, labels = axes[0][0].get_legend_handles_labels()
    if len(policies) < rows * cols:
        axes[-1][-1].legend(handles, labels, loc="center")
    else:
        fig.legend(handles, labels, loc="upper right")
    n = cells[(policies[0], occluders[0])]["n"]
    fig.suptitle(f"Table I: success vs occluder count ({n} seeded scenes per cell, "
                 f"≥ {100 * cfg['reveal']:.0f} % revealed within {cfg['max_actions']} actions)")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    also = (f"; dashed: {ours_source} (scenarios/table1_ours.json)" if ours_cells else "")
    F.save(fig, "table1_success",
           f"Data: {source} (scripts/table1 = laxray bench --config scenarios/table1.json){also}; "
           f"drawn by scripts/figures. Bands: Wilson 95 % intervals; {PAPER_SOURCE}.")


def table1_steps(F, result, source):
    cfg = result["config"]
    policies, occluders = cfg["policies"], cfg["occluders"]
    steps = {}
    for r in result["rollouts"]:
        if r["success"]:
            steps.setdefault((r["policy"], r["occluders"]), []).append(r["steps"])
    fig, axes = plt.subplots(1, len(occluders), figsize=(3.4 * len(occluders), 4.3), sharey=True,
                             squeeze=False)
    top = max([cfg["max_actions"]] + [max(v) for v in steps.values()])
    for j, n in enumerate(occluders):
        ax = axes[0][j]
        for i, p in enumerate(policies):
            s = steps.get((p, n), [])
            c = color(p, i)
            if s:
                # a discrete violin: a bar per step count, as wide as its count (the most
                # frequent count full width)
                counts = {k: s.count(k) for k in set(s)}
                most = max(counts.values())
                for k, m in counts.items():
                    w = 0.8 * m / most
                    ax.barh(k, w, left=i - w / 2, height=0.8, color=c, alpha=0.55, linewidth=0)
                mean = sum(s) / len(s)
                ax.plot([i - 0.35, i + 0.35], [mean, mean], color="black", lw=1.5,
                        label="ours: mean" if i == 0 else None)
            if p in PAPER_TABLE1 and n in PAPER_TABLE1[p]["steps"]:
                ax.plot(i, PAPER_TABLE1[p]["steps"][n], "o", mfc="none", mec="black", mew=1.3, ms=7,
                        label="paper: mean" if i == 0 else None)
            ax.text(i, top + 0.55, f"n={len(s)}", ha="center", fontsize=7)
        ax.set_xticks(range(len(policies)))
        ax.set_xticklabels([display(p) for p in policies], rotation=55, ha="right", fontsize=8)
        ax.set_title(f"{n} occluders")
        ax.set_ylim(0.3, top + 1.1)
        ax.set_yticks(range(1, top + 1))
        ax.grid(axis="y", alpha=0.3)
        if j == 0:
            ax.set_ylabel("actions to success")
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper right", fontsize=8)
    fig.suptitle("Table I: actions to success (bar width ∝ rollouts that succeeded after that "
                 "many actions; n = successes)", x=0.45)
    fig.tight_layout(rect=(0, 0.05, 0.93, 1))
    F.save(fig, "table1_steps",
           f"Data: {source} (per-rollout records; scripts/table1); drawn by scripts/figures. "
           f"Black line: our mean over successes; {PAPER_SOURCE}, Step Avg.")


def der_horizon(F, result, source, command):
    cfg = result["config"]
    cells = bench_cells(result)
    ders = sorted({p for p in cfg["policies"] if p.startswith("der") and p[3:].isdigit()},
                  key=lambda p: int(p[3:]))
    if not ders:
        F.skip("DER horizon sweep", f"{source} has no DER-n policies")
        return
    horizons = [int(p[3:]) for p in ders]
    occluders = cfg["occluders"]
    has_dar = "dar" in cfg["policies"]
    panels = occluders + ["all"]
    fig, axes = plt.subplots(1, len(panels), figsize=(2.9 * len(panels), 3.8), sharey=True,
                             squeeze=False)
    for j, n in enumerate(panels):
        ax = axes[0][j]
        ns = occluders if n == "all" else [n]

        def pooled(p):
            s = sum(cells[(p, m)]["successes"] for m in ns if (p, m) in cells)
            t = sum(cells[(p, m)]["n"] for m in ns if (p, m) in cells)
            return s, t

        ys, lo, hi = [], [], []
        for p in ders:
            s, t = pooled(p)
            a, b = wilson(s, t)
            ys.append(100 * s / t)
            lo.append(100 * (s / t - a))
            hi.append(100 * (b - s / t))
        ax.errorbar(horizons, ys, yerr=[lo, hi], fmt="o-", color="#2ca02c", capsize=3,
                    label="ours (Wilson 95 %)")
        paper = []
        for h, p in zip(horizons, ders):
            v = PAPER_TABLE1.get(p, {}).get("success", {})
            if all(m in v for m in ns):
                paper.append((h, sum(v[m] for m in ns) / len(ns)))
        if paper:
            ax.plot([h for h, _ in paper], [v for _, v in paper], "o", mfc="none", mec="black",
                    mew=1.3, ms=8, label="paper")
        if has_dar:
            s, t = pooled("dar")
            ax.axhline(100 * s / t, color="#1f77b4", ls="--", lw=1, label="ours: DAR")
        ax.set_title("all counts" if n == "all" else f"{n} occluders")
        ax.set_xticks(horizons)
        ax.set_xlabel("DER horizon n")
        ax.set_ylim(0, 105)
        ax.grid(alpha=0.3)
        if j == 0:
            ax.set_ylabel("success (%)")
            ax.legend(loc="lower left", fontsize=7)
    fig.suptitle("DER-n: success vs look-ahead horizon")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    F.save(fig, "der_horizon", f"Data: {source} ({command}); drawn by scripts/figures. "
           f"'all counts': pooled over the occluder counts (paper: mean of its cells); "
           f"{PAPER_SOURCE}.")


def noise_sweep(F, sweep, source):
    runs = {r["run"]: r for r in sweep["runs"]}
    policies = sweep["config"]["policies"]
    levels = [r for r in ("none", "low", "medium", "high") if r in runs]
    parts = [r for r in runs if r.startswith("medium_")]
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.3), sharey=True,
                             gridspec_kw={"width_ratios": [len(levels), len(parts) + 2]})

    def draw(ax, names, labels):
        k = len(policies)
        for i, p in enumerate(policies):
            xs, ys, lo, hi = [], [], [], []
            for x, name in enumerate(names):
                e = runs[name]["policies"].get(p)
                if e is None:
                    continue
                s = round(e["success"] * e["n"])
                a, b = wilson(s, e["n"])
                xs.append(x + (i - (k - 1) / 2) * 0.1)
                ys.append(100 * e["success"])
                lo.append(100 * (e["success"] - a))
                hi.append(100 * (b - e["success"]))
            ax.errorbar(xs, ys, yerr=[lo, hi], fmt="o-" if ax is axes[0] else "o", color=color(p, i),
                        capsize=2, ms=4, lw=1, label=display(p))
        ax.set_xticks(range(len(names)))
        ax.set_xticklabels(labels, rotation=0 if ax is axes[0] else 20)
        ax.grid(alpha=0.3)

    draw(axes[0], levels, levels)
    axes[0].set_title("noise level (all components)")
    axes[0].set_ylabel("success (%)")
    axes[0].set_ylim(0, 105)
    axes[0].legend(loc="lower left", fontsize=8)
    names = [r for r in ("none", "medium") if r in runs] + parts
    draw(axes[1], names, [n.replace("medium_", "") + (" only" if n.startswith("medium_") else "")
                          for n in names])
    axes[1].set_title("the medium level's components alone")
    cfg = sweep["config"]
    n = runs[levels[0]]["policies"][policies[0]]["n"]
    fig.suptitle(f"Sensor-noise sweep: {n} rollouts per point (occluders {cfg['occluders']} × "
                 f"{cfg['scenes']} scenes), the same scenes and noise draws for every policy")
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    F.save(fig, "noise_sweep", f"Data: {source} (scripts/noise_sweep; levels "
           f"scenarios/noise/*.json); drawn by scripts/figures. Bars: Wilson 95 % intervals.")


def ablations(F, data, source):
    """Each variant's change to each claim's contrast, with its 95 % interval: one panel per
    contrast, one row per variant (results/ablations.json, scripts/ablations)."""
    if data.get("format") != "laxray.ablations/2":
        F.skip("ablations", f"{source} is not laxray.ablations/2")
        return
    variants = list(data.get("variants", {}).items())
    contrasts = data.get("contrasts", [])
    if not variants or not contrasts:
        F.skip("ablations", f"{source} has no variants")
        return
    fig, axes = plt.subplots(1, len(contrasts), figsize=(2.3 * len(contrasts) + 2.6,
                                                        0.34 * len(variants) + 1.9), sharey=True)
    axes = list(axes) if len(contrasts) > 1 else [axes]
    ys = list(range(len(variants)))[::-1]
    lim = 5.0
    for k, (ax, c) in enumerate(zip(axes, contrasts)):
        for y, (name, v) in zip(ys, variants):
            ch = v["contrasts"][k]
            if ch is None:
                continue
            d, (lo, hi) = 100 * ch["change"], ch["ci"]
            col = "#c62828" if hi < 0 else "#1a7f37" if lo > 0 else "#444"
            ax.plot([100 * lo, 100 * hi], [y, y], color=col, lw=2)
            ax.plot(d, y, "s" if v["same_scenes"] else "o", color=col, ms=5)
            lim = max(lim, 100 * max(abs(lo), abs(hi)) * 1.1)
        base = data["default_contrasts"][k]
        title = c["label"]
        if base is not None:
            title += f"\n(default {100 * base['value']:+.1f})"
        ax.set_title(title, fontsize=8)
        ax.axvline(0, color="black", lw=0.8)
        ax.grid(axis="x", alpha=0.3)
        ax.tick_params(labelsize=7)
    for ax in axes:
        ax.set_xlim(-lim, lim)
    axes[0].set_yticks(ys)
    axes[0].set_yticklabels([f"{n} ({'paired' if v['same_scenes'] else 'unpaired'})"
                             for n, v in variants], fontsize=8)
    axes[0].set_ylim(-0.6, len(variants) - 0.4)
    fig.supxlabel("change of the contrast, variant − default (points), 95 % interval",
                  fontsize=9)
    fig.suptitle("Ablations judged by the paper's claims (squares: same scenes, paired; "
                 "circles: other scenes, unpaired)", fontsize=10)
    fig.tight_layout(rect=(0, 0.04, 1, 0.95))
    proto = data.get("protocol", {})
    command = proto.get("command") if isinstance(proto, dict) else None
    F.save(fig, "ablations", f"Data: {source}" + (f" ({command})" if command else "") +
           "; drawn by scripts/figures.")


def optimality_gap(F, data, source):
    """Success of each policy next to the optimum's per occluder count, and its mean extra pushes
    over the optimum on the scenes both solve (results/optimality.json, the largest protocol)."""
    if data.get("format") != "laxray.optimality/1" or not data.get("protocols"):
        F.skip("optimality gap", f"{source} is not laxray.optimality/1")
        return
    proto = max(data["protocols"], key=lambda p: p["scenes"])
    occ = proto["occluders"]
    keys = [str(o) for o in occ]
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.4))
    opt = proto["optimum"]
    a.plot(occ, [100 * opt[k]["success"] for k in keys], "k-", lw=3, label="optimum")
    for i, (policy, row) in enumerate(proto["policies"].items()):
        c = color(policy, i)
        a.plot(occ, [100 * row[k]["success"] for k in keys], "o-", color=c, label=display(policy))
        xs = [o for o, k in zip(occ, keys) if row[k]["extra_pushes"] is not None]
        b.plot(xs, [row[str(o)]["extra_pushes"] for o in xs], "o-", color=c, label=display(policy))
    a.set_xlabel("occluders")
    a.set_ylabel("success (%)")
    a.set_xticks(occ)
    a.set_ylim(0, 105)
    a.grid(alpha=0.3)
    a.legend(fontsize=8, loc="lower left")
    a.set_title("success: each policy and the optimum")
    b.axhline(0, color="black", lw=3)
    b.set_xlabel("occluders")
    b.set_ylabel("extra pushes over the optimum")
    b.set_xticks(occ)
    b.grid(alpha=0.3)
    b.set_title("mean extra pushes on the scenes both solve (0 = the optimum)")
    fig.suptitle(f"The optimality gap: {proto['scenes']} seeded scenes per occluder count "
                 "(the optimum plans on the true state; privileged/optimal.hpp)")
    fig.tight_layout(rect=(0, 0.05, 1, 0.95))
    F.save(fig, "optimality_gap", f"Data: {source} (protocol {proto['name']}; "
           "scripts/optimality); drawn by scripts/figures.")


def stacked_table(F, data, source):
    """The stacked protocol's table (results/stacked.json, scripts/stacked): each policy's success
    per occluder count, and its median steps with the quartiles as error bars."""
    if data.get("format") != "laxray.stacked/1" or not data.get("cells"):
        F.skip("stacked table", f"{source} is not laxray.stacked/1")
        return
    occ = data["config"]["occluders"]
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.4))
    for i, policy in enumerate(data["policies"]):
        row = data["cells"][policy]
        c = "black" if policy == "optimal" else color(policy, i)
        lw = 3 if policy == "optimal" else 1.5
        a.plot(occ, [100 * row[str(o)]["success_rate"] for o in occ], "o-", color=c, lw=lw,
               label=display(policy))
        xs = [o for o in occ if row[str(o)]["steps_median"] is not None]
        med = [row[str(o)]["steps_median"] for o in xs]
        lo = [m - row[str(o)]["steps_q1"] for m, o in zip(med, xs)]
        hi = [row[str(o)]["steps_q3"] - m for m, o in zip(med, xs)]
        b.errorbar([o + 0.12 * (i - 1) for o in xs], med, yerr=[lo, hi], fmt="o-", color=c,
                   lw=lw, capsize=3, label=display(policy))
    for ax in (a, b):
        ax.set_xlabel("occluders (objects: + 1, the target)")
        ax.set_xticks(occ)
        ax.grid(alpha=0.3)
    a.set_ylabel("success (%)")
    a.set_ylim(0, 105)
    a.legend(fontsize=8, loc="lower left")
    a.set_title("success")
    b.set_ylabel("steps (successful rollouts)")
    b.set_title("median steps, (Q1, Q3) as bars")
    pending = data.get("pending") or []
    fig.suptitle(f"The stacked protocol: {data['config']['scenes']} seeded stacked scenes per count"
                 + (f" (pending: {', '.join(pending)})" if pending else ""))
    fig.tight_layout(rect=(0, 0.05, 1, 0.95))
    F.save(fig, "stacked_table", f"Data: {source} (scripts/stacked); drawn by scripts/figures.")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", default="results", help="folder of the result files")
    ap.add_argument("--out", default=None, help="output folder (default RESULTS/figures)")
    args = ap.parse_args()
    plt.rcParams.update({"svg.hashsalt": "laxray", "font.size": 9})
    F = Figures(args.results, args.out or os.path.join(args.results, "figures"))

    # Table I: success, steps, and (without a sweep file of its own) the DER horizons 1..3
    t1 = F.load("table1.json", "Table I figures")
    t1_src = F.path("table1.json")
    ours_src = F.path("table1_ours.json")
    ours = None
    if os.path.exists(ours_src):
        with open(ours_src) as f:
            ours = json.load(f)
    if t1 is not None:
        table1_success(F, t1, t1_src, ours, ours_src)
        table1_steps(F, t1, t1_src)
    sweep = F.path("der_horizon.json")
    if os.path.exists(sweep):
        with open(sweep) as f:
            data = json.load(f)
        if data.get("format") == "laxray.bench/1":
            der_horizon(F, data, sweep, "laxray bench; the command's options are its config")
        else:
            F.skip("DER horizon sweep", f"{sweep} is not a laxray.bench/1 result")
    elif t1 is not None:
        der_horizon(F, t1, t1_src, "scripts/table1: its der1, der2, der3 columns")
    else:
        F.skip("DER horizon sweep", "neither results/der_horizon.json nor results/table1.json")

    noise = F.load("noise_sweep.json", "noise sweep")
    if noise is not None:
        noise_sweep(F, noise, F.path("noise_sweep.json"))
    abl = F.load("ablations.json", "ablations")
    if abl is not None:
        ablations(F, abl, F.path("ablations.json"))
    gap = F.load("optimality.json", "optimality gap")
    if gap is not None:
        optimality_gap(F, gap, F.path("optimality.json"))
    stacked = F.load("stacked.json", "stacked table")
    if stacked is not None:
        stacked_table(F, stacked, F.path("stacked.json"))
    print(f"figures: {len(F.made)} figures, {len(F.skipped)} skipped")
    return 0


if __name__ == "__main__":
    sys.exit(main())
