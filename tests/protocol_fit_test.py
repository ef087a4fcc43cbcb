#!/usr/bin/python3
"""scripts/protocol_fit's statistics, design and committed result, run by CTest.

Checks: the chi^2 tail against known quantiles (even and odd df), Welch's t and its df on a
hand-computed case, the steps fit leaving out a cell with fewer than two successes, the
32-run design (the fraction and its fold-over: distinct runs, main effects orthogonal to
every two-factor interaction together but not in the fraction alone, the aliases named as
the fraction's columns show them), and results/protocol_fit.json (format
laxray.protocol_fit/2): each run's two chi^2 recomputed from its cells, the fold-over the
fraction reversed, the best run the first by the stated criterion. Stdlib only.
usage: protocol_fit_test.py SOURCE_DIR
"""
import itertools
import json
import math
import os
import sys
from importlib.machinery import SourceFileLoader

from checks import Checks


def close(a, b, tol=1e-9):
    return abs(a - b) <= tol * max(1.0, abs(b))


def main():
    root = os.path.abspath(sys.argv[1])
    sys.path.insert(0, os.path.join(root, "scripts"))
    script = os.path.join(root, "scripts", "protocol_fit")
    pf = SourceFileLoader("protocol_fit", script).load_module()
    la = pf.la
    check = Checks()

    # the chi^2 tail: closed forms against the tables' 5 % quantiles and e^-1
    check(close(la.chi2_sf(2.0, 2), math.exp(-1)), "chi2_sf(2, 2) = e^-1")
    for x, df in ((3.841458820694124, 1), (7.814727903251178, 3), (41.33713815142739, 28),
                  (40.11327206941359, 27)):
        check(close(la.chi2_sf(x, df), 0.05, 1e-9), f"chi2_sf at the 95 % quantile of {df} df")
    check(close(pf.critical(28), 41.33713815142739, 1e-9), "critical(28) inverts chi2_sf")

    # Welch: means 2 and 1, SDs 1 and 2, sizes 4 and 8 (by hand: t = 1/sqrt(0.75),
    # df = 0.75^2 / (0.25^2/3 + 0.5^2/7))
    w = la.welch(2.0, 1.0, 4, 1.0, 2.0, 8)
    check(close(w["t"], 1 / math.sqrt(0.75)), "Welch t by hand")
    check(close(w["df"], 0.5625 / (0.0625 / 3 + 0.25 / 7)), "Welch-Satterthwaite df by hand")
    check(la.welch(2.0, 1.0, 1, 1.0, 2.0, 8) is None, "Welch: no statistic with one value")

    # the steps fit: every cell at the paper's mean with its SD, but one cell with one success
    steps = {}
    for policy, row in la.PAPER_STEPS.items():
        for occ, (m, s) in row.items():
            steps[(policy, occ)] = [m - s, m + s]  # mean m, sample SD s * sqrt(2)
    steps[("scan", 8)] = [3]
    fit = pf.steps_fit(steps)
    check(fit["df"] == 27 and fit["left_out"] == ["scan@8"], "a one-success cell is left out")
    check(close(fit["chi2"], 0.0, 1e-12) and fit["p"] == 1.0, "equal means: chi^2 0, p 1")
    steps[("dar", 2)] = [1, 1, 1, 1]  # SD 0 on our side: the paper's SD alone
    fit = pf.steps_fit(steps)
    k = 0.98 * 50
    check(close(fit["chi2"], (1 - 1.36) ** 2 / (0.77 ** 2 / k)), "SD 0 on our side")
    dar2 = next(c for c in fit["cells"] if c["policy"] == "dar" and c["occluders"] == 2)
    check(dar2["t"] < 0 and fit["lower"] == sum(1 for c in fit["cells"]
                                                if c["t"] is not None and c["t"] < 0),
          "fewer steps: t < 0, counted below the paper's")

    # the design: 32 distinct runs; main effects free of two-factor interactions together
    runs = pf.design()
    letters = [l for l, _, _ in pf.FACTORS]
    codes = {"".join(l for l in letters if lv[l]) for _, lv in runs}
    check(len(runs) == 32 and len(codes) == 32, "32 distinct runs")
    check(all(h == "foldover" and all(lv[l] == 1 - runs[i][1][l] for l in letters)
              for i, (h, lv) in enumerate(runs[16:])), "the fold-over reverses every level")

    def sign(lv, word):
        return math.prod(1 if lv[l] else -1 for l in word)

    def aliased(rs):
        return {(x, a + b) for x in letters for a, b in itertools.combinations(letters, 2)
                if x not in (a, b) and sum(sign(lv, x + a + b) for _, lv in rs) != 0}
    check(not aliased(runs), "the 32 runs: every main effect orthogonal to every 2fi")
    check(all(sum(sign(lv, a + b) for _, lv in runs) == 0
              for a, b in itertools.combinations(letters, 2)), "main effects orthogonal")
    in_fraction = aliased(runs[:16])
    named = {(x, p) for x in letters for p in pf.two_factor_aliases(x)}
    check(in_fraction == named, "the fraction's aliases are those two_factor_aliases names")
    check(pf.two_factor_aliases("A") == ["BK", "EJ"], "A is aliased with BK and EJ")

    # the committed result
    with open(os.path.join(root, "results", "protocol_fit.json")) as f:
        out = json.load(f)
    check(out["format"] == "laxray.protocol_fit/2", "format laxray.protocol_fit/2")
    check(len(out["runs"]) == 32 and sum(r["half"] == "foldover" for r in out["runs"]) == 16,
          "32 runs, 16 of them the fold-over")
    for r in out["runs"] + [out["fresh"]]:
        name = r.get("code") or "(1)"
        st = r["steps"]
        ts = []
        for c in st["cells"]:
            w = (la.welch(c["ours"], c["ours_sd"], c["ours_n"], c["paper"], c["paper_sd"],
                          c["paper_n"]) if c["ours_sd"] is not None else None)
            check((w is None) == (c["t"] is None) and (w is None or close(w["t"], c["t"])),
                  f"{name}: {c['policy']}@{c['occluders']} Welch t recomputed")
            if w:
                ts.append(w["t"])
        check(len(st["cells"]) == 28 and st["df"] == len(ts) and
              close(st["chi2"], sum(t * t for t in ts)), f"{name}: steps chi^2 = sum t^2")
        check(close(r["p"], la.chi2_sf(r["chi2"], r["df"])) and
              close(st["p"], la.chi2_sf(st["chi2"], st["df"])), f"{name}: p of both chi^2")
    best = min(out["runs"], key=pf.criterion)
    check(best["code"] == out["best"]["code"] == out["fresh"]["code"],
          "the best run is the first by the criterion, and the fresh run is it")
    return check.exit_code("protocol_fit_test")


if __name__ == "__main__":
    sys.exit(main())
