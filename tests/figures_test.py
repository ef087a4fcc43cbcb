"""scripts/figures on copies of the committed result files, run by CTest.

Checks: the figures of the files present are written (SVG and PNG), a missing file's figure
is skipped with a printed note and no picture, the ablations forest plot is drawn from a file
of the laxray.ablations/1 schema, and the output bytes do not change between two runs.
Exits 77 (CTest: skipped) when Debian's python3-matplotlib is not installed.
usage: figures_test.py SOURCE_DIR
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

from checks import Checks

SKIP = 77


def main():
    root = os.path.abspath(sys.argv[1])
    if subprocess.run(["/usr/bin/python3", "-c", "import matplotlib"],
                      capture_output=True).returncode != 0:
        print("skipped: /usr/bin/python3 has no matplotlib (scripts/setup installs it)")
        return SKIP
    check = Checks()

    def figures(results):
        p = subprocess.run([os.path.join(root, "scripts/figures"), "--results", results],
                           capture_output=True, text=True)
        check(p.returncode == 0, f"scripts/figures exits 0 ({p.stderr.strip()[-300:]})")
        return p.stdout

    with tempfile.TemporaryDirectory(prefix="laxray_figures_") as tmp:
        # nothing at all: every figure skipped with a note
        empty = os.path.join(tmp, "empty")
        os.makedirs(empty)
        out = figures(empty)
        check("skipped Table I figures" in out, "no table1.json: Table I figures skipped")
        check("skipped noise sweep" in out, "no noise_sweep.json: noise figure skipped")
        check("skipped optimality gap" in out, "no optimality.json: its figure skipped")
        check("skipped stacked table" in out, "no stacked.json: the stacked table skipped")
        check(not os.path.exists(os.path.join(empty, "figures")), "nothing drawn from no data")

        # the committed Table I and noise sweep
        res = os.path.join(tmp, "results")
        os.makedirs(res)
        for name in ("table1.json", "noise_sweep.json", "optimality.json"):
            shutil.copy(os.path.join(root, "results", name), res)
        out = figures(res)
        fig = os.path.join(res, "figures")
        for name in ("table1_success", "table1_steps", "der_horizon", "noise_sweep",
                     "optimality_gap"):
            for ext in ("svg", "png"):
                p = os.path.join(fig, f"{name}.{ext}")
                check(os.path.exists(p) and os.path.getsize(p) > 1000, f"{name}.{ext} written")
        # a stacked table of the schema scripts/stacked writes (a test fixture: two policies,
        # two counts)
        def cell(rate, med):
            return {"n": 10, "successes": int(10 * rate), "success_rate": rate,
                    "steps_median": med, "steps_q1": med - 1 if med else None,
                    "steps_q3": med + 1 if med else None, "steps_mean": med}
        with open(os.path.join(res, "stacked.json"), "w") as f:
            json.dump({"format": "laxray.stacked/1", "config": {"occluders": [5, 8], "scenes": 10},
                       "policies": ["dar", "optimal"], "pending": ["darss"],
                       "cells": {"dar": {"5": cell(0.5, 3), "8": cell(0.0, None)},
                                 "optimal": {"5": cell(1.0, 1), "8": cell(0.9, 2)}}}, f)
        out = figures(res)
        for ext in ("svg", "png"):
            p = os.path.join(fig, f"stacked_table.{ext}")
            check(os.path.exists(p) and os.path.getsize(p) > 1000, f"stacked_table.{ext} written")
        os.remove(os.path.join(res, "stacked.json"))
        check("skipped ablations" in out and not os.path.exists(os.path.join(fig, "ablations.png")),
              "no ablations.json: ablations skipped")
        with open(os.path.join(fig, "table1_success.svg")) as f:
            svg = f.read()
        check(os.path.join(res, "table1.json") in svg, "the caption names the data file")
        check("scripts/figures" in svg, "the caption names the command")

        # an ablations file of the schema the ablation runner writes (a test fixture)
        contrasts = [{"id": "dar_mdar", "label": "DAR − M-DAR"},
                     {"id": "dar_scan", "label": "DAR − Scan"}]

        def change(d, paired):
            return {"id": "x", "default": 0.05, "variant": 0.05 + d, "change": d,
                    "ci": [d - 0.03, d + 0.03], "n": 800, "n_default": 800, "paired": paired}
        variants = {"variant a": {"same_scenes": True, "contrasts": [change(-0.05, True), None]},
                    "variant b": {"same_scenes": False,
                                  "contrasts": [change(0.02, False), change(0.01, False)]}}
        with open(os.path.join(res, "ablations.json"), "w") as f:
            json.dump({"format": "laxray.ablations/2", "protocol": {}, "contrasts": contrasts,
                       "default_contrasts": [{"value": 0.05}, {"value": 0.1}],
                       "variants": variants}, f)
        before = {n: open(os.path.join(fig, n), "rb").read() for n in os.listdir(fig)}
        figures(res)
        check(os.path.exists(os.path.join(fig, "ablations.svg")), "ablations forest plot written")
        same = all(open(os.path.join(fig, n), "rb").read() == b for n, b in before.items())
        check(same, "a second run writes the same bytes")

    return check.exit_code("figures test")


if __name__ == "__main__":
    sys.exit(main())
