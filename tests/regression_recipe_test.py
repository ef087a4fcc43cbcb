"""docs/regression.md's recipe for a user's CI runs as written: every command of its ```bash
blocks, then every `run:` step of its workflow (```yaml) but the one named "(setup)", in a
scratch repository holding a small protocol at scenarios/ci_regression.json, with `laxray` on
the PATH and GITHUB_STEP_SUMMARY pointing at a file. The unchanged candidate passes every step;
with a regression planted in the candidate's protocol, the compare step exits 1 and still writes
the summary.

    regression_recipe_test.py <laxray binary> <source dir>
"""
import json
import os
import re
import subprocess
import sys
import tempfile

laxray, source = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
page = open(os.path.join(source, "docs", "regression.md")).read()

# the commands: one per line of each bash block, in order
bash_commands = [line for block in re.findall(r"^```bash\n(.*?)^```$", page, re.S | re.M)
                 for line in block.splitlines() if line.strip()]
# the workflow's run: steps, named (a one-line run or a `run: |` block)
yaml_blocks = re.findall(r"^```yaml\n(.*?)^```$", page, re.S | re.M)
if len(yaml_blocks) != 1:
    sys.exit(f"regression_recipe: expected one yaml block, found {len(yaml_blocks)}")
steps, name = [], None
lines = yaml_blocks[0].splitlines()
i = 0
while i < len(lines):
    line = lines[i]
    m = re.match(r"\s*- name: (.*)", line)
    if m:
        name = m.group(1)
    m = re.match(r"(\s*)run: (.*)", line)
    if m:
        indent, body = len(m.group(1)), m.group(2)
        if body == "|":
            body_lines = []
            while i + 1 < len(lines) and (not lines[i + 1].strip() or
                                          len(lines[i + 1]) - len(lines[i + 1].lstrip()) > indent):
                i += 1
                body_lines.append(lines[i].strip())
            body = "\n".join(body_lines)
        steps.append((name, body))
    i += 1
if not bash_commands or len(steps) < 3:
    sys.exit(f"regression_recipe: found {len(bash_commands)} bash commands and {len(steps)} "
             "workflow steps; the page lost its recipe")
workflow = [(n, b) for n, b in steps if "(setup)" not in n]

# 320 pairs, as the project's own protocol per policy: enough for --margin 2 on an unchanged run
protocol = {"policies": ["dar"], "occluders": [2, 6], "scenes": 160, "seed": 11}


def run(cmd, cwd, env):
    p = subprocess.run(["bash", "-c", cmd], cwd=cwd, env=env, capture_output=True, text=True,
                       timeout=600)
    return p.returncode, p.stdout + p.stderr


with tempfile.TemporaryDirectory() as repo:
    bindir = os.path.join(repo, ".bin")
    os.makedirs(bindir)
    os.symlink(laxray, os.path.join(bindir, "laxray"))
    os.makedirs(os.path.join(repo, "scenarios"))
    os.makedirs(os.path.join(repo, "baselines"))
    summary = os.path.join(repo, "summary.md")
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ["PATH"],
               GITHUB_STEP_SUMMARY=summary)
    scenario = os.path.join(repo, "scenarios", "ci_regression.json")
    json.dump(protocol, open(scenario, "w"))

    # the bash blocks, in order: the baseline, a candidate, the gate, the gated baseline update
    for cmd in bash_commands:
        code, out = run(cmd, repo, env)
        if code != 0:
            sys.exit(f"regression_recipe: `{cmd}` exited {code}:\n{out[-2000:]}")
        print(f"regression_recipe: ok: {cmd}")
    report = json.load(open(os.path.join(repo, "compare.json")))
    assert report["format"] == "laxray.compare/1" and not report["regressed"], report["verdict"]
    assert os.path.getsize(os.path.join(repo, "compare.md")) > 0

    # the workflow on the unchanged protocol: every step passes, the summary is written
    for name, body in workflow:
        code, out = run(body, repo, env)
        if code != 0:
            sys.exit(f"regression_recipe: workflow step '{name}' exited {code}:\n{out[-2000:]}")
        print(f"regression_recipe: ok: workflow step '{name}'")
    text = open(summary).read()
    assert "## laxray compare: no regression" in text, text[:300]

    # a planted regression: the compare step fails with 1 and still posts the summary
    json.dump(dict(protocol, perception_error={"kind": "missed", "strength": 0.9}),
              open(scenario, "w"))
    os.remove(summary)
    codes = []
    for name, body in workflow:
        code, out = run(body, repo, env)
        codes.append(code)
    if codes[-1] != 1 or any(codes[:-1]):
        sys.exit(f"regression_recipe: with a planted regression the steps exited {codes}; "
                 "expected 0 for all but the compare step's 1")
    text = open(summary).read()
    assert "## laxray compare: **regressed**" in text, text[:300]
    print(f"regression_recipe: the planted regression fails the gate (steps exited {codes})")
print(f"regression_recipe ok: {len(bash_commands)} commands, {len(workflow)} workflow steps")
