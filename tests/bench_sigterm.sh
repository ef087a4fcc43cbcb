#!/usr/bin/env bash
# A bench stopped by SIGTERM (what Slurm sends before it kills a pre-empted or timed-out task)
# mid-run, before its first timed checkpoint: it exits non-zero, the rollouts finished so far
# are in the -o file (complete: false), and --resume finishes the run with exactly the trace
# hashes of an uninterrupted one.
#   tests/bench_sigterm.sh <laxray> <python3>
set -euo pipefail
laxray=$1 python=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# 80 DER-1/DER-2 rollouts on 20 scenes, 1 thread, checkpoints every 30 s (none before the
# signal); the stopped run is held after its first finished rollout (bench's test hook
# LAXRAY_BENCH_HOLD_FILE), so the signal lands mid-run on a fast machine or a slow one
args=(bench --policies der1,der2 --occluders 6,8 --scenes 20 --threads 1 --checkpoint-seconds 30)
"$laxray" "${args[@]}" -q -o "$work/whole.json"

touch "$work/hold"
LAXRAY_BENCH_HOLD_FILE="$work/hold" "$laxray" "${args[@]}" -o "$work/stopped.json" >/dev/null \
  2>"$work/stderr" &
pid=$!
for _ in $(seq 1 1200); do
  grep -q "^bench: held while" "$work/stderr" 2>/dev/null && break
  sleep 0.1
done
grep -q "^bench: held while" "$work/stderr" || {
  echo "bench_sigterm: the bench never held; stderr:" >&2
  cat "$work/stderr" >&2
  exit 1
}
kill -TERM "$pid"
set +e
wait "$pid"
rc=$?
set -e
if ((rc == 0)); then
  echo "bench_sigterm: the stopped bench exited 0" >&2
  exit 1
fi
grep -q "stopped (SIGTERM)" "$work/stderr" || {
  echo "bench_sigterm: no stop message; stderr:" >&2
  cat "$work/stderr" >&2
  exit 1
}
kept=$("$python" -c "import json, sys; r = json.load(open(sys.argv[1])); assert r['complete'] is False; print(len(r['rollouts']))" "$work/stopped.json")
((kept > 0 && kept < 80)) || {
  echo "bench_sigterm: $kept rollouts kept" >&2
  exit 1
}
"$laxray" "${args[@]}" -q --resume -o "$work/stopped.json" 2>"$work/resume.err"
"$python" - "$work/whole.json" "$work/stopped.json" <<'PY'
import json, sys
whole, resumed = (json.load(open(p)) for p in sys.argv[1:])
assert resumed["complete"] is True and resumed["timing"]["rollouts_resumed"] > 0
assert [r["trace_hash"] for r in whole["rollouts"]] == [r["trace_hash"] for r in resumed["rollouts"]]
print(f"bench_sigterm ok: {resumed['timing']['rollouts_resumed']} rollouts kept across SIGTERM")
PY
