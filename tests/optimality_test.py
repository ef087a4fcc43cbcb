#!/usr/bin/python3
"""scripts/optimality's test of the same scenes and rules, run by CTest.

Checks: a result written before a key existed reads as that key's legacy value (not today's
default), so it pairs with today's results where it ran the same rules and not where it did not;
a key without a legacy value that a result lacks keeps it another protocol; the stacked family's
keys are compared only where `stacked` is on; every key LEGACY names is an option of its section
in docs/options.md (generated from the option tables, so a misspelt key cannot go unread); and
results/optimality.json joins Table I's FCN results (the committed table1_fcn.json, written
before the stacked keys existed). Stdlib only.
usage: optimality_test.py SOURCE_DIR
"""
import copy
import json
import os
import re
import sys
from importlib.machinery import SourceFileLoader

from checks import Checks


def option_keys(path):
    """docs/options.md's keys per section ("" for the top level)."""
    keys, section = {}, None
    with open(path) as f:
        for line in f:
            if line.startswith("## "):
                m = re.match(r"## `(\w+)`", line)
                section = m.group(1) if m else ""
            m = re.match(r"\| `(\w+)` \|", line)
            if m and section is not None:
                keys.setdefault(section, set()).add(m.group(1))
    return keys


def main():
    root = os.path.abspath(sys.argv[1])
    sys.path.insert(0, os.path.join(root, "scripts"))
    opt = SourceFileLoader("optimality", os.path.join(root, "scripts", "optimality")).load_module()
    check = Checks()

    # today's configuration (Table I's, written with every key) and one written before the
    # stacked family, the step-counting readings and the candidates' named readings existed
    with open(os.path.join(root, "results", "table1.json")) as f:
        today = json.load(f)["config"]
    old = copy.deepcopy(today)
    for k in ("count_final_observation", "count_futile_pushes", "threshold_check"):
        del old[k]
    for path in opt.LEGACY:
        section, _, k = path.partition(".")
        if k:
            old[section].pop(k, None)
    check(opt.differing(old, today) == [], "a result without the newer keys is today's protocol")

    # a legacy value is what the result meant, not today's default: stacked_footprint_scale was
    # 1.5 when added; with `stacked` on the old result differs from today's 2
    on = copy.deepcopy(today)
    on["generator"]["stacked"] = True
    old_on = copy.deepcopy(old)
    old_on["generator"]["stacked"] = True
    check(opt.differing(old_on, on) == ["generator.stacked_footprint_scale"],
          "stacked on: the legacy footprint scale 1.5 differs from today's 2")
    check(today["generator"]["stacked_footprint_scale"] == 2.0,
          "today's result writes the footprint scale 2")
    # with `stacked` off the stacked family's keys are not read, whatever their values
    other = copy.deepcopy(today)
    other["generator"]["stack_levels"] = 5
    check(opt.differing(other, today) == [], "stacked off: stack_levels is not compared")
    check(opt.differing(other, on) == ["generator.stack_levels", "generator.stacked"],
          "stacked on one side: the family is compared")

    # a legacy value that is not the other result's value: another protocol
    wide = copy.deepcopy(today)
    wide["candidates"]["slot_width"] = 2.0
    check(opt.differing(old, wide) == ["candidates.slot_width"],
          "a missing key's legacy value against another value differs")
    late = copy.deepcopy(today)
    late["threshold_check"] = "before_push"
    check(opt.differing(old, late) == ["threshold_check"], "a top-level legacy value compared")

    # a key with no legacy value: a result lacking it is another protocol
    no_legacy = copy.deepcopy(today)
    del no_legacy["candidates"]["blade_margin"]
    check(opt.differing(no_legacy, today) == ["candidates.blade_margin"],
          "a missing key without a legacy value differs")
    gone = copy.deepcopy(today)
    del gone["seed"]
    check(opt.differing(gone, today) == ["seed"], "a missing top-level key differs")
    try:
        opt.check_same_scenes(wide, old, "test")
        check(False, "check_same_scenes refuses differing rules")
    except SystemExit as e:
        check("candidates.slot_width" in str(e), "check_same_scenes names the key")

    # every legacy and conditional key is an option of its section
    keys = option_keys(os.path.join(root, "docs", "options.md"))
    for path in dict.fromkeys([*opt.LEGACY, *opt.READ_ONLY_WHEN,
                 *(f"{p.partition('.')[0]}.{o}" for p, (o, _) in opt.READ_ONLY_WHEN.items())]):
        section, _, k = path.partition(".")
        section, k = (section, k) if k else ("", section)
        check(k in keys.get(section, set()), f"{path} is an option (docs/options.md)")
    check(all(k in opt.SAME_SCENES for k in opt.LEGACY if "." not in k),
          "top-level legacy keys are compared")

    # the committed table joins the FCN results written before the stacked keys
    with open(os.path.join(root, "results", "table1_fcn.json")) as f:
        fcn = json.load(f)["config"]
    check("stacked" not in fcn["generator"] and opt.differing(fcn, today) == [],
          "results/table1_fcn.json (no stacked keys) is Table I's protocol")
    with open(os.path.join(root, "results", "optimality.json")) as f:
        out = json.load(f)
    t1 = next(p for p in out["protocols"] if p["name"] == "table1")
    check(any(k.endswith("_fcn") for k in t1["policies"]),
          "results/optimality.json holds Table I's FCN rows")
    return check.exit_code("optimality_test")


if __name__ == "__main__":
    sys.exit(main())
