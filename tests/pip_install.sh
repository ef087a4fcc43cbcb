#!/usr/bin/env bash
# `pip install .` as a user runs it: a fresh virtual environment (Debian's NumPy through
# --system-site-packages), offline, with Debian's build tools, reusing this build tree
# (LAXRAY_CMAKE_BUILD_DIR, so only the module's target is brought up to date); then, from
# another folder and without PYTHONPATH, a gymnasium-style loop and laxray.bench.
#   tests/pip_install.sh <build dir> <source dir> <python3>
set -euo pipefail
build=$1 source=$2 python=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
unset PYTHONPATH
"$python" -m venv --system-site-packages "$work/venv"
LAXRAY_CMAKE_BUILD_DIR="$build" "$work/venv/bin/python" -m pip install -q --no-build-isolation \
  --no-index --no-deps "$source"
cd "$work"
"$work/venv/bin/python" - <<'PY'
import sys

import laxray

# installed into the environment, not found in a build tree
assert laxray.__file__.startswith(sys.prefix), laxray.__file__
env = laxray.ShelfEnv(occluders=4)
policy = laxray.Policy("dar")
obs, info = env.reset(seed=3)
steps, terminated, truncated = 0, False, False
while not (terminated or truncated):
    decision = policy.decide(info["observation"])
    if not decision["has_action"]:
        break
    obs, reward, terminated, truncated, info = env.step(decision["action"])
    steps += 1
result = laxray.bench(policies=["dar"], occluders=[2], scenes=1, threads=1)
assert laxray.FcnPerception().name == "fcn"
print("pip install ok:", laxray.__version__, steps, "pushes,",
      result["rollouts"][0]["trace_hash"])
PY
