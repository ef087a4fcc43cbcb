#!/usr/bin/env python3
"""Table I's DAR column driven from Python through BatchEnv, against `laxray bench --policies dar`
on the same threads, in one run; writes the record (Markdown) to the given file.

    PYTHONPATH=build/python /usr/bin/python3 bench/perf/python_batchenv.py build/laxray \
        [--threads 2] [--scenes 50] [--occluders 2,4,6,8] [--out results/bench_python.md]

Both sides run the same scenes with the oracle perception: the CLI's bench runs first, and the
Python loop plays the occluder counts and the base seed that bench's result records in its
config (`--occluders`, passed to the CLI, changes them; without it the bench's default, Table
I's 2, 4, 6, 8 x 50 scenes). The rates count everything from scene generation to the last
rollout. Python's loop: observe all (C++ threads), decide all (C++ threads, GIL released),
step all (C++ threads).
"""
import argparse
import json
import os
import platform
import subprocess
import tempfile
import time

import numpy as np

import laxray


def run_cli(cli, threads, scenes, occluders):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "dar.json")
        extra = ["--occluders", occluders] if occluders else []
        t0 = time.perf_counter()
        subprocess.run([cli, "bench", "--policies", "dar", "--threads", str(threads),
                        "--scenes", str(scenes), *extra, "-q", "-o", out], check=True)
        wall = time.perf_counter() - t0
        return json.load(open(out)), wall


def run_batch(threads, scenes, occluders, seed):
    """every rollout: (success, steps), in the bench's order (occluders, then scene)"""
    t0 = time.perf_counter()
    occ = np.array([n for n in occluders for _ in range(scenes)], dtype=np.int32)
    seeds = np.array([laxray.scene_seed(seed, n, k) for n in occluders for k in range(scenes)],
                     dtype=np.uint64)
    batch = laxray.BatchEnv(len(seeds), threads=threads)
    batch.reset(seeds, occ)
    policies = [laxray.Policy("dar", laxray.OraclePerception(batch.env(i)))
                for i in range(batch.size)]
    n = batch.size
    active = np.ones(n, dtype=np.uint8)
    steps = np.zeros(n, dtype=np.int32)
    objects = np.zeros(n, dtype=np.int32)
    visible = np.zeros(n, dtype=np.float64)
    done = np.zeros(n, dtype=np.uint8)
    while active.any():
        pushes, has = laxray.decide_batch(policies, batch.observe(active), active, threads)
        active &= has
        batch.step(pushes, active, objects, visible, done)
        steps += active
        active &= 1 - done
    wall = time.perf_counter() - t0
    revealed = [batch.env(i).revealed for i in range(n)]
    return list(zip(revealed, steps.tolist())), wall


def machine(result):
    """the machine the CLI's bench result says it ran on (bench/machine_context.hpp)"""
    m = result.get("timing", {}).get("machine")
    if not m:
        return f"{platform.node()} ({os.cpu_count()} CPUs)"
    return (f"{m['host_name']}: {m['cpu_model']}, {m['num_cpus']} CPUs ({m['cpu_simd']}), "
            f"{m['compiler']}, {m['build_type']}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cli")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--scenes", type=int, default=50)
    ap.add_argument("--occluders", default="",
                    help="occluder counts, a comma list passed to the CLI's bench (default: "
                         "its own, 2,4,6,8)")
    ap.add_argument("--out", default="")
    a = ap.parse_args()
    cli_result, cli_wall = run_cli(a.cli, a.threads, a.scenes, a.occluders)
    # the scenes the CLI ran, from its result's config
    occluders, seed = cli_result["config"]["occluders"], cli_result["config"]["seed"]
    rollouts, py_wall = run_batch(a.threads, a.scenes, occluders, seed)
    want = [(r["success"], r["steps"]) for r in cli_result["rollouts"]]
    same = rollouts == want
    n = len(rollouts)
    cli_rate, py_rate = n / cli_wall, n / py_wall
    lines = [
        "# Table I's DAR column from Python (BatchEnv) vs `laxray bench`",
        "",
        f"Recorded by `bench/perf/python_batchenv.py` on {machine(cli_result)}, "
        f"{a.threads} threads, {n} rollouts "
        f"({a.scenes} scenes x occluder counts {', '.join(map(str, occluders))}), one run.",
        "",
        "| driver | wall (s) | rollouts/s |",
        "|---|---:|---:|",
        f"| `laxray bench --policies dar --threads {a.threads}` | {cli_wall:.2f} | {cli_rate:.1f} |",
        f"| Python: `BatchEnv` + `decide_batch` | {py_wall:.2f} | {py_rate:.1f} |",
        "",
        f"Ratio Python / CLI: **{py_rate / cli_rate:.2f}**. Every rollout's success and steps "
        f"equal the CLI's: {'yes' if same else 'NO'}.",
        "",
    ]
    text = "\n".join(lines)
    print(text)
    if a.out:
        open(a.out, "w").write(text)
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
