"""Statistics and the paper's claims over laxray bench results (stdlib only).

Used by scripts/ablations and scripts/claims. A result file (bench/BENCH_SCHEMA.md) becomes a
success table {(policy, occluders, scene): bool}; comparisons between two policies (or two
variants of one) on the same scenes are paired (exact McNemar), comparisons between different
scenes (a generator ablation) are unpaired (Fisher's exact test).
"""
import json
import math
import statistics

POLICY_NAMES = {"scan": "Scan", "gupta": "Gupta-2013", "mdar": "M-DAR", "dar": "DAR",
                "der1": "DER-1", "der2": "DER-2", "der3": "DER-3"}
ALPHA = 0.05


def machines(paths):
    """The machine contexts (a bench result's timing.machine, bench/machine_context.hpp) of the
    bench results at `paths`, each machine once (by host, CPU, compiler and build type): where a
    derived result was computed. A result without one (an older bench) is left out."""
    out, seen = [], set()
    for path in paths:
        with open(path) as f:
            t = json.load(f).get("timing", {})
        contexts = [t.get("machine")] + [s.get("timing", {}).get("machine")
                                         for s in t.get("shards", [])]
        for m in contexts:
            if not isinstance(m, dict):
                continue
            key = tuple(m.get(k) for k in ("host_name", "cpu_model", "cpu_simd", "compiler",
                                           "build_type"))
            if key not in seen:
                seen.add(key)
                out.append(m)
    return out


def machines_markdown(contexts):
    """A result's closing line naming its machines (machines() above), as bench's Timing line
    names its one."""
    if not contexts:
        return ""
    names = [f"{m.get('cpu_model', '?')}, {m.get('num_cpus', '?')} CPUs ({m.get('cpu_simd', '?')}), "
             f"{m.get('compiler', '?')}, {m.get('build_type', '?')}" for m in contexts]
    return "\nMachine: " + "; ".join(names) + ".\n"


def load_successes(path):
    """{(policy, occluders, scene): success} of a bench result file, and its config."""
    with open(path) as f:
        result = json.load(f)
    if not result.get("complete", True):
        raise SystemExit(f"{path}: an incomplete (checkpoint) result")
    table = {}
    for r in result["rollouts"]:
        table[(r["policy"], r["occluders"], r["scene"])] = bool(r["success"])
    return table, result["config"]


def load_steps(path):
    """{(policy, occluders, scene): steps} of a bench result file's successful rollouts (the
    steps as the run counted them: the bench's count_* options)."""
    with open(path) as f:
        result = json.load(f)
    return {(r["policy"], r["occluders"], r["scene"]): r["steps"]
            for r in result["rollouts"] if r["success"]}


def quartiles(values):
    """(median, Q1, Q3) with the 'inclusive' quantile rule; None when empty."""
    if not values:
        return None
    if len(values) == 1:
        return (values[0], values[0], values[0])
    q = statistics.quantiles(values, n=4, method="inclusive")
    return (statistics.median(values), q[0], q[2])


def binom_two_sided(k, n):
    """Exact two-sided binomial test of k successes in n at p = 1/2 (McNemar's exact test)."""
    if n == 0:
        return 1.0
    k = min(k, n - k)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2.0 ** n
    return min(1.0, 2.0 * tail)


def paired(a, b):
    """Paired comparison of two success lists on the same scenes: b_count = a succeeded and b
    failed, c_count = the reverse; diff = rate(b) - rate(a) with a 95 % Wald interval of the
    paired difference; exact McNemar p."""
    assert len(a) == len(b)
    n = len(a)
    only_a = sum(1 for x, y in zip(a, b) if x and not y)
    only_b = sum(1 for x, y in zip(a, b) if y and not x)
    diff = (only_b - only_a) / n if n else 0.0
    var = ((only_a + only_b) - (only_b - only_a) ** 2 / n) / n ** 2 if n else 0.0
    half = 1.959964 * math.sqrt(max(var, 0.0))
    return {"n": n, "b": only_a, "c": only_b, "rate_a": sum(a) / n if n else 0.0,
            "rate_b": sum(b) / n if n else 0.0, "diff": diff, "ci": [diff - half, diff + half],
            "p": binom_two_sided(only_a, only_a + only_b), "test": "exact McNemar (paired)"}


def _log_hypergeom(k, n1, n2, m):
    # P(X = k): k successes among n1 draws of group 1, m successes in all, n1 + n2 rollouts
    lc = lambda n, r: math.lgamma(n + 1) - math.lgamma(r + 1) - math.lgamma(n - r + 1)
    return lc(n1, k) + lc(n2, m - k) - lc(n1 + n2, m)


def fisher_two_sided(s1, n1, s2, n2):
    """Fisher's exact test of two proportions (two-sided: tables no likelier than observed)."""
    m = s1 + s2
    lo, hi = max(0, m - n2), min(n1, m)
    observed = _log_hypergeom(s1, n1, n2, m)
    total = 0.0
    for k in range(lo, hi + 1):
        lp = _log_hypergeom(k, n1, n2, m)
        if lp <= observed + 1e-9:
            total += math.exp(lp)
    return min(1.0, total)


def unpaired(a, b):
    """Unpaired comparison of two success lists (different scenes): diff = rate(b) - rate(a)
    with a 95 % Wald interval, Fisher's exact p."""
    n1, n2 = len(a), len(b)
    p1, p2 = sum(a) / n1, sum(b) / n2
    diff = p2 - p1
    half = 1.959964 * math.sqrt(p1 * (1 - p1) / n1 + p2 * (1 - p2) / n2)
    return {"n": n1, "n_b": n2, "b": None, "c": None, "rate_a": p1, "rate_b": p2, "diff": diff,
            "ci": [diff - half, diff + half], "p": fisher_two_sided(sum(a), n1, sum(b), n2),
            "test": "Fisher exact (unpaired: different scenes)"}


def trend(rates_by_count):
    """Cochran-Armitage test for a trend in success over occluder counts.
    rates_by_count: [(occluders, successes, n)]. Returns (z, two-sided p); z < 0 = falling."""
    N = sum(n for _, _, n in rates_by_count)
    S = sum(s for _, s, _ in rates_by_count)
    p = S / N
    t = sum(x * (s - n * p) for x, s, n in rates_by_count)
    sx = sum(n * x for x, _, n in rates_by_count)
    sxx = sum(n * x * x for x, _, n in rates_by_count)
    var = p * (1 - p) * (sxx - sx * sx / N)
    if var <= 0:
        return 0.0, 1.0
    z = t / math.sqrt(var)
    return z, math.erfc(abs(z) / math.sqrt(2))


def column(table, policy, occluders=None):
    """Success list of a policy over its scenes, ordered by (occluders, scene)."""
    keys = sorted(k for k in table if k[0] == policy and (occluders is None or k[1] in occluders))
    return keys, [table[k] for k in keys]


def pair_columns(table_a, pa, table_b, pb, occluders=None):
    """The two success lists on the scenes both have, in the same order."""
    ka, _ = column(table_a, pa, occluders)
    kb, _ = column(table_b, pb, occluders)
    common = sorted(set(k[1:] for k in ka) & set(k[1:] for k in kb))
    return ([table_a[(pa,) + s] for s in common], [table_b[(pb,) + s] for s in common])


def better(cmp):
    """Verdict of "b is better than a" from a paired/unpaired comparison."""
    if cmp["diff"] > 0 and cmp["p"] < ALPHA:
        return "reproduced"
    if cmp["diff"] < 0 and cmp["p"] < ALPHA:
        return "reversed"
    return "not reproduced"


def composite(claim_id, text, tests, labels):
    """A claim made of several comparisons that must all hold: reproduced when every part is;
    reversed when every part is reversed; otherwise the parts' verdicts are named."""
    verdicts = [better(t) for t in tests]
    if all(v == "reproduced" for v in verdicts):
        verdict = "reproduced"
    elif all(v == "reversed" for v in verdicts):
        verdict = "reversed"
    else:
        named = ", ".join(f"{l}: {v}" for l, v in zip(labels, verdicts))
        verdict = ("partly" if "reproduced" in verdicts else "not reproduced") + f" ({named})"
    weakest = min(tests, key=lambda t: t["diff"])
    return {"id": claim_id, "claim": text, "tests": tests, "n": tests[0]["n"],
            "effect": weakest["diff"], "p": weakest["p"], "verdict": verdict,
            "parts": {l: v for l, v in zip(labels, verdicts)}}


def occluder_counts(table):
    return sorted({k[1] for k in table})


def evaluate_claims(table):
    """The paper's five claims (§VI-B) on one success table. Returns a list of claim dicts:
    id, claim, tests (each a comparison with its name), effect, p, n, verdict."""
    counts = occluder_counts(table)
    many = [c for c in counts if c >= 6]
    claims = []

    def cmp(base, better_one, occ=None):
        a, b = pair_columns(table, base, table, better_one, occ)
        out = paired(a, b)
        out["name"] = f"{POLICY_NAMES[better_one]} vs {POLICY_NAMES[base]}" + (
            f" at {','.join(map(str, occ))} occluders" if occ else "")
        return out

    # 1. the history encoding helps: DAR > M-DAR
    t = cmp("mdar", "dar")
    claims.append({"id": "history", "claim": "History helps: DAR succeeds more often than M-DAR",
                   "tests": [t], "n": t["n"], "effect": t["diff"], "p": t["p"],
                   "verdict": better(t)})
    # 2. the target-shape prior helps, most at many occluders: DAR > Gupta-2013
    t = cmp("gupta", "dar")
    per = [cmp("gupta", "dar", [c]) for c in counts]
    largest_at = max(per, key=lambda x: x["diff"])["name"] if per else ""
    verdict = better(t)
    if verdict == "reproduced" and per and max(per, key=lambda x: x["diff"]) not in per[-2:]:
        verdict = "partly (the gain is not largest at many occluders)"
    claims.append({"id": "shape_prior",
                   "claim": "The target-shape prior helps: DAR succeeds more often than "
                            "Gupta-2013, most at many occluders",
                   "tests": [t] + per, "n": t["n"], "effect": t["diff"], "p": t["p"],
                   "largest_gain": largest_at, "verdict": verdict})
    # 3. success falls as occluders grow, for every policy (Cochran-Armitage trend)
    tests, worst_p, all_fall = [], 0.0, True
    for policy in POLICY_NAMES:
        if not any(k[0] == policy for k in table):
            continue
        rows = []
        for c in counts:
            _, col = column(table, policy, [c])
            rows.append((c, sum(col), len(col)))
        z, p = trend(rows)
        tests.append({"name": f"{POLICY_NAMES[policy]}: trend over {counts}", "z": z, "p": p,
                      "rates": [s / n for _, s, n in rows], "n": sum(n for _, _, n in rows),
                      "test": "Cochran-Armitage trend"})
        worst_p = max(worst_p, p)
        all_fall = all_fall and z < 0 and p < ALPHA
    claims.append({"id": "occluders", "claim": "Success falls as the number of occluders grows "
                   "(every policy)", "tests": tests, "n": tests[0]["n"] if tests else 0,
                   "effect": max(t["z"] for t in tests) if tests else 0.0, "p": worst_p,
                   "verdict": "reproduced" if all_fall else "not reproduced"})
    # 4. DER-2 beats DAR and DER-3 at many occluders (6 and 8)
    t1, t2 = cmp("dar", "der2", many), cmp("der3", "der2", many)
    claims.append(composite("der2", "DER-2 succeeds more often than DAR and DER-3 at 6-8 "
                            "occluders", [t1, t2], ["vs DAR", "vs DER-3"]))
    # 5. Scan is worse than DAR and DER-n
    others = ("dar", "der1", "der2", "der3")
    claims.append(composite("scan", "Scan succeeds less often than DAR and DER-n",
                            [cmp("scan", o) for o in others],
                            [f"{POLICY_NAMES[o]} vs Scan" for o in others]))
    return claims


def pct(x):
    return f"{100 * x:.1f}"


def fmt_p(p):
    return f"{p:.2g}" if p >= 1e-4 else f"{p:.1e}"


# The claims' contrasts (what judges a protocol or an ablation): the paper's better policy
# minus the other, per scene; a group (DER-n) counts as the mean of its policies' successes on the scene; `many` restricts the
# contrast to the scenes with 6 or more occluders (claim 4's setting).
CONTRASTS = [
    {"id": "dar_mdar", "label": "DAR − M-DAR", "better": ["dar"], "worse": ["mdar"]},
    {"id": "dar_gupta", "label": "DAR − Gupta-2013", "better": ["dar"], "worse": ["gupta"]},
    {"id": "dar_scan", "label": "DAR − Scan", "better": ["dar"], "worse": ["scan"]},
    {"id": "dern_scan", "label": "DER-n − Scan", "better": ["der1", "der2", "der3"],
     "worse": ["scan"]},
    {"id": "der2_dar", "label": "DER-2 − DAR (6–8 occl.)", "better": ["der2"], "worse": ["dar"],
     "many": True},
    {"id": "der2_der3", "label": "DER-2 − DER-3 (6–8 occl.)", "better": ["der2"],
     "worse": ["der3"], "many": True},
]


def contrast_per_scene(table, c):
    """{(occluders, scene): mean success of c's better policies - of its worse ones} over the
    scenes where every one of them ran."""
    scenes = {k[1:] for k in table}
    out = {}
    for s in scenes:
        if c.get("many") and s[0] < 6:
            continue
        keys_b = [(p,) + s for p in c["better"]]
        keys_w = [(p,) + s for p in c["worse"]]
        if all(k in table for k in keys_b + keys_w):
            out[s] = (sum(table[k] for k in keys_b) / len(keys_b) -
                      sum(table[k] for k in keys_w) / len(keys_w))
    return out


def _mean_se(values):
    n = len(values)
    m = sum(values) / n
    var = sum((v - m) ** 2 for v in values) / (n - 1) if n > 1 else 0.0
    return m, math.sqrt(var / n)


def contrast_value(table, c):
    """A contrast on one table: mean per-scene difference with a 95 % interval (normal)."""
    v = list(contrast_per_scene(table, c).values())
    if not v:
        return None
    m, se = _mean_se(v)
    return {"id": c["id"], "value": m, "ci": [m - 1.959964 * se, m + 1.959964 * se],
            "n": len(v)}


def contrast_change(base, variant, c, same_scenes):
    """How a variant changes a contrast: paired over the scenes both ran (the mean per-scene
    change) when they are the same scenes, else the difference of two independent means; a
    95 % interval either way. None when either side lacks the contrast's policies."""
    vb, vv = contrast_per_scene(base, c), contrast_per_scene(variant, c)
    if same_scenes:
        common = sorted(set(vb) & set(vv))
        if not common:
            return None
        d = [vv[s] - vb[s] for s in common]
        m, se = _mean_se(d)
        dm = sum(vb[s] for s in common) / len(common)
        vm = sum(vv[s] for s in common) / len(common)
        n, nb = len(common), len(common)
    else:
        if not vb or not vv:
            return None
        dm, seb = _mean_se(list(vb.values()))
        vm, sev = _mean_se(list(vv.values()))
        m, se = vm - dm, math.sqrt(seb ** 2 + sev ** 2)
        n, nb = len(vv), len(vb)
    return {"id": c["id"], "default": dm, "variant": vm, "change": m,
            "ci": [m - 1.959964 * se, m + 1.959964 * se], "n": n, "n_default": nb,
            "paired": same_scenes}


# The paper's Table I success rates (%), LAX-RAY §VI-B (also drawn by scripts/figures.py)
PAPER_SUCCESS = {
    "scan": {2: 98, 4: 82, 6: 62, 8: 58}, "gupta": {2: 97, 4: 88, 6: 71, 8: 46},
    "mdar": {2: 90, 4: 76, 6: 58, 8: 53}, "dar": {2: 98, 4: 96, 6: 87, 8: 66},
    "der1": {2: 98, 4: 92, 6: 79, 8: 63}, "der2": {2: 97, 4: 92, 6: 89, 8: 71},
    "der3": {2: 94, 4: 89, 6: 85, 8: 66},
}


# The paper's Table I steps over successful rollouts, LAX-RAY §VI-B: (mean, SD) per policy and
# occluder count; a cell's successes are its rate (PAPER_SUCCESS) times its 50 scenes
PAPER_STEPS = {
    "scan": {2: (1.53, 0.95), 4: (3.24, 2.42), 6: (3.06, 2.56), 8: (3.59, 2.30)},
    "gupta": {2: (1.34, 0.56), 4: (2.27, 1.48), 6: (2.99, 2.21), 8: (3.61, 2.75)},
    "mdar": {2: (1.37, 0.72), 4: (2.13, 1.52), 6: (2.58, 2.00), 8: (2.44, 1.68)},
    "dar": {2: (1.36, 0.77), 4: (2.33, 1.78), 6: (2.79, 2.06), 8: (3.40, 2.47)},
    "der1": {2: (1.36, 0.67), 4: (2.37, 1.79), 6: (3.04, 2.30), 8: (3.13, 2.25)},
    "der2": {2: (1.80, 0.93), 4: (2.57, 1.93), 6: (3.32, 2.14), 8: (3.94, 2.65)},
    "der3": {2: (1.99, 1.19), 4: (3.21, 2.02), 6: (3.82, 2.44), 8: (4.08, 2.54)},
}


def step_means(default_steps, variant_steps, policy, occ, scenes=None):
    """The mean steps over successful rollouts of one (policy, occluders) cell under the
    default and under a variant: the default's over `scenes` (a set of (occluders, scene), the
    variant's own scenes when they are the same) or all of its own; None when the variant has
    no success there."""
    v = [n for (p, o, k), n in variant_steps.items() if p == policy and o == occ]
    d = [n for (p, o, k), n in default_steps.items()
         if p == policy and o == occ and (scenes is None or (o, k) in scenes)]
    if not v:
        return None
    return {"default": sum(d) / len(d) if d else None, "variant": sum(v) / len(v),
            "n_default": len(d), "n_variant": len(v)}
PAPER_SCENES = 50


def load_cell_steps(path):
    """{(policy, occluders): [steps of each successful rollout]} of a bench result file (the
    paper's convention: steps are counted over the successful rollouts only)."""
    with open(path) as f:
        result = json.load(f)
    out = {}
    for r in result["rollouts"]:
        cell = out.setdefault((r["policy"], r["occluders"]), [])
        if r["success"]:
            cell.append(r["steps"])
    return out


def mean_sd(values):
    """Mean and sample SD (n - 1) of a list; SD None for fewer than two values."""
    n = len(values)
    m = sum(values) / n if n else None
    sd = math.sqrt(sum((v - m) ** 2 for v in values) / (n - 1)) if n > 1 else None
    return m, sd


def welch(m1, s1, n1, m2, s2, n2):
    """Welch's t of two means from their SDs and sizes (t > 0: the first is larger) and its
    Welch-Satterthwaite degrees of freedom; None when either side has fewer than two values or
    both SDs are 0."""
    if n1 < 2 or n2 < 2:
        return None
    v1, v2 = s1 * s1 / n1, s2 * s2 / n2
    if v1 + v2 <= 0:
        return None
    df = (v1 + v2) ** 2 / (v1 * v1 / (n1 - 1) + v2 * v2 / (n2 - 1))
    return {"t": (m1 - m2) / math.sqrt(v1 + v2), "df": df}


def chi2_sf(x, df):
    """P(X > x) for X ~ chi^2 with df degrees of freedom (closed forms for even and odd df)."""
    if x <= 0:
        return 1.0
    half = x / 2
    if df % 2 == 0:
        term, total = 1.0, 1.0
        for i in range(1, df // 2):
            term *= half / i
            total += term
        return min(1.0, math.exp(-half) * total)
    total = math.erfc(math.sqrt(half))
    term = math.sqrt(2 * x / math.pi) * math.exp(-half)
    for i in range(1, (df + 1) // 2):
        total += term
        term *= x / (2 * i + 1)
    return min(1.0, total)


def cell_change(base, variant, policy, occ, same_scenes):
    """A variant's change of one (policy, occluders) success rate: paired on the scenes both
    ran, else unpaired; None when the variant did not run that cell."""
    if same_scenes:
        a, b = pair_columns(base, policy, variant, policy, [occ])
        if not a:
            return None
        return paired(a, b)
    _, a = column(base, policy, [occ])
    _, b = column(variant, policy, [occ])
    if not a or not b:
        return None
    return unpaired(a, b)
