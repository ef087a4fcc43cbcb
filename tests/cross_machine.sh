#!/usr/bin/env bash
# A stand-in for other machines (docs/determinism.md): the CI regression protocol's first 10 scenes
# per occluder count (every built-in policy, the optimum included; 400 rollouts) run with each library's run-time CPU dispatch forced to other
# instruction sets gives the committed baseline's trace hashes, rollout for rollout, on whatever
# machine this runs; so does the learned perception (forced against unforced), and so do a few
# rollouts on valgrind's virtual CPU (its own instruction set and arithmetic).
#   tests/cross_machine.sh <laxray> <python3> <source dir> [--no-valgrind]
set -euo pipefail
laxray=$1 python=$2 src=$3 valgrind=${4:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$src"  # the scenario's relative paths (models/fcn.onnx) are the source tree's
config="$src/scenarios/ci_regression.json"
baseline="$src/tests/baselines/ci_regression.json"

# every rollout of $1 has the trace hash of the same rollout in $2 (and $1 has rollouts)
same_hashes() {
  "$python" - "$1" "$2" "$3" <<'PY'
import json, sys
got, want, what = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), sys.argv[3]
ref = {(r["policy"], r["occluders"], r["scene"]): r["trace_hash"] for r in want["rollouts"]}
bad = [r for r in got["rollouts"] if ref.get((r["policy"], r["occluders"], r["scene"])) != r["trace_hash"]]
assert got["rollouts"], what + ": no rollouts"
for r in bad[:10]:
    print(f"  {r['policy']} / {r['occluders']} occluders / scene {r['scene']}: {r['trace_hash']}"
          f" (want {ref.get((r['policy'], r['occluders'], r['scene']))})", file=sys.stderr)
if bad:
    sys.exit(f"cross_machine: {what}: {len(bad)} of {len(got['rollouts'])} rollouts differ")
print(f"cross_machine: {what}: {len(got['rollouts'])} rollouts, the same trace hashes")
PY
}

has_flag() { grep -m1 '^flags' /proc/cpuinfo | grep -qw "$1"; }

# libm (glibc's ifuncs) without AVX2 / FMA, OpenCV at SSE2 only, Embree's kernels one by one
no_simd_libm="glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F,-AVX"
no_simd_opencv="AVX2,FMA3,AVX,FP16,POPCNT,SSE4.2,SSE4.1,SSSE3"
isas=(sse2 sse4.2 avx)
has_flag avx2 && isas+=(avx2)
has_flag avx512f && has_flag avx512bw && has_flag avx512vl && has_flag avx512dq && isas+=(avx512)
for isa in "${isas[@]}"; do
  env=(LAXRAY_EMBREE_ISA="$isa")
  [[ $isa == sse2 ]] && env+=(GLIBC_TUNABLES="$no_simd_libm" OPENCV_CPU_DISABLE="$no_simd_opencv")
  env "${env[@]}" "$laxray" bench --config "$config" --scenes 10 --threads 2 -q -o "$work/$isa.json" \
    2>"$work/$isa.err"
  same_hashes "$work/$isa.json" "$baseline" "${env[*]}"
done

# the FCN on 6-occluder scenes: OpenCV told to dispatch to SSE2 alone (and Embree and libm too)
# changes no decision
fcn=(bench --config "$config" --perception fcn --policies dar,der1,unveil,belief --occluders 6
  --scenes 3 --threads 2 -q)
"$laxray" "${fcn[@]}" -o "$work/fcn.json"
LAXRAY_EMBREE_ISA=sse2 GLIBC_TUNABLES="$no_simd_libm" OPENCV_CPU_DISABLE="$no_simd_opencv" \
  "$laxray" "${fcn[@]}" -o "$work/fcn_sse2.json" 2>"$work/fcn.err"
same_hashes "$work/fcn_sse2.json" "$work/fcn.json" "fcn perception, OpenCV at SSE2"

# valgrind's virtual CPU: no AVX-512, its own emulation of every instruction
if [[ "$valgrind" != "--no-valgrind" ]] && command -v valgrind >/dev/null; then
  valgrind --tool=none -q "$laxray" bench --config "$config" --policies dar,der2,unveil,belief,optimal \
    --occluders 6 --scenes 2 --threads 1 -q -o "$work/valgrind.json"
  same_hashes "$work/valgrind.json" "$baseline" "valgrind --tool=none"
fi
echo "cross_machine ok"
