#!/usr/bin/env python3
"""Markdown table of the engine benchmarks from Google Benchmark JSON (stdlib only).

usage: scripts/bench_table.py results/bench_engine.json results/bench_engine.md

The table uses the median of the repetitions (CPU time) and shows the coefficient of
variation next to it. Everything below the NOTES marker in an existing output file is kept,
so hand-written notes survive a rerun.
"""
import json
import re
import sys

NOTES = "<!-- notes below this line are kept by scripts/bench_table.py -->"
TIME_UNITS = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def fmt_time(value, unit):
    seconds = value * TIME_UNITS[unit]
    for name, scale in (("s", 1.0), ("ms", 1e-3), ("µs", 1e-6)):
        if seconds >= scale:
            return f"{seconds / scale:.3g} {name}" if seconds / scale < 100 else f"{seconds / scale:.0f} {name}"
    return f"{seconds / 1e-9:.3g} ns"


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    src, dst = sys.argv[1], sys.argv[2]
    with open(src) as f:
        data = json.load(f)
    ctx = data.get("context", {})

    # aggregates by run name: {"BM_Render/occluders:2": {"median": {...}, "cv": {...}}}
    runs, order = {}, []
    for b in data["benchmarks"]:
        name = b.get("run_name", b["name"])
        kind = b.get("aggregate_name", "median" if b.get("run_type") == "iteration" else None)
        if kind is None:
            continue
        if name not in runs:
            runs[name] = {}
            order.append(name)
        runs[name].setdefault(kind, b)

    def occluders(name):
        m = re.search(r"occluders:(\d+)", name)
        return int(m.group(1)) if m else None

    def mray(b):
        for key in ("Mray/s", "render_Mray/s"):
            if key in b:
                return b[key]
        return None

    raw = {occluders(n): mray(r["median"]) for n, r in runs.items()
           if n.startswith("BM_RawPackets16/") and "median" in r}

    lines = [
        "# Engine benchmarks",
        "",
        "Recorded by `scripts/bench_engine` (Google Benchmark, 1 thread, 3 repetitions; median "
        "shown, CV = coefficient of variation over the repetitions). Times are CPU time of the "
        "benchmark thread. See `bench/README.md` for what each benchmark measures.",
        "",
        f"- machine: {ctx.get('num_cpus', '?')} vCPU, {ctx.get('cpu_model', 'unknown CPU')}, "
        f"{ctx.get('mhz_per_cpu', '?')} MHz; load average at start "
        f"{', '.join(f'{x:.2f}' for x in ctx.get('load_avg', []))}",
        f"- run: {ctx.get('date', '?')} on {ctx.get('host_name', '?')}; Embree "
        f"{ctx.get('embree_version', '?')}; benchmark library build type "
        f"{ctx.get('library_build_type', '?')} (Debian's package, which does not affect the "
        "measured code)",
        "",
        "| benchmark | time (median) | CV | Mray/s | ratio to raw packets |",
        "|---|---:|---:|---:|---:|",
    ]
    for name in order:
        r = runs[name]
        if "median" not in r:
            continue
        b = r["median"]
        cv = r.get("cv", {}).get("cpu_time")
        rate = mray(b)
        ratio = ""
        if name.startswith("BM_RenderVsRawPackets/"):
            ratio = f"{b['ratio']:.2f} (interleaved)"
        elif rate is not None and raw.get(occluders(name)):
            ratio = f"{rate / raw[occluders(name)]:.2f}"
        lines.append(
            f"| `{name}` | {fmt_time(b['cpu_time'], b['time_unit'])} | "
            f"{'' if cv is None else f'{100 * cv:.1f}%'} | "
            f"{'' if rate is None else f'{rate:.1f}'} | {ratio} |")

    lines += [
        "",
        "The ratio of `BM_Render` / `BM_RawSingle1` rows divides the medians of benchmarks timed "
        "at different moments, which drifts on a shared machine; the interleaved "
        "`BM_RenderVsRawPackets` rows time render and raw packets in the same iterations and are "
        "the figure the goal below uses.",
    ]

    # goals
    lines += ["", "## Goals", ""]
    for name in order:
        if name.startswith("BM_RenderVsRawPackets/") and "median" in runs[name]:
            q = runs[name]["median"]["ratio"]
            lines.append(f"- render / raw rtcIntersect16 packets, {occluders(name)} occluders: "
                         f"**{q:.2f}x** (goal >= 0.8x: {'met' if q >= 0.8 else 'NOT met'})")
    for name in order:
        if name.startswith("BM_SetState/") and "median" in runs[name]:
            b = runs[name]["median"]
            us = b["cpu_time"] * TIME_UNITS[b["time_unit"]] / 1e-6
            lines.append(f"- set_state, {occluders(name)} occluders: **{us:.1f} µs** "
                         f"(goal <= 100 µs: {'met' if us <= 100 else 'NOT met'})")

    notes = ""
    try:
        with open(dst) as f:
            old = f.read()
        if NOTES in old:
            notes = old.split(NOTES, 1)[1]
    except FileNotFoundError:
        pass
    text = "\n".join(lines) + "\n\n" + NOTES + (notes if notes else "\n")
    with open(dst, "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
