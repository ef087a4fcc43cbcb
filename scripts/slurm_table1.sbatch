#!/usr/bin/env bash
#SBATCH --job-name=laxray-table1
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=00:30:00
#SBATCH --output=laxray-%x-%A_%a.out
#
# Table I on a Slurm cluster: a job array runs one shard of scenarios/table1.json per array task
# (laxray bench --shard ${SLURM_ARRAY_TASK_ID}/${SLURM_ARRAY_TASK_COUNT}), then a job that
# depends on the whole array (afterok) merges the shards into results/table1.json and
# results/table1.md, which equal a single-machine run of scripts/table1 apart from "timing".
# A shard holds every policy's rollouts of its scenes (scene units are dealt round-robin), so
# shards are balanced and each scene is generated once.
#
# Usage, from the repository root on the login node, after scripts/setup has built build/laxray:
#   scripts/slurm_table1.sbatch submit [SHARDS]     # default 14 shards: submits array + merge
# which does what you can also do by hand:
#   mkdir -p results/shards
#   jid=$(sbatch --parsable --array=0-13 scripts/slurm_table1.sbatch)
#   sbatch --dependency=afterok:$jid --export=ALL,LAXRAY_STEP=merge,LAXRAY_SHARDS=14 \
#     scripts/slurm_table1.sbatch
# A failed or pre-empted array task can be resubmitted alone (sbatch --array=<i> ...): shards
# checkpoint into their -o file and run with --resume, so finished rollouts are kept.
#
# env: BUILD_DIR (default build), RESULTS_DIR (default results), SCENARIO (default
#      scenarios/table1.json), LAXRAY_BENCH_ARGS (extra bench flags, e.g. "--scenes 5")
# Outside Slurm the array step can be tried by hand, e.g.
#   SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_TASK_COUNT=2 scripts/slurm_table1.sbatch
#   SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=2 scripts/slurm_table1.sbatch
#   LAXRAY_STEP=merge LAXRAY_SHARDS=2 scripts/slurm_table1.sbatch
set -euo pipefail

# under Slurm the script runs from a spool copy: use the submission folder
cd "${SLURM_SUBMIT_DIR:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
build="${BUILD_DIR:-build}"
results="${RESULTS_DIR:-results}"
scenario="${SCENARIO:-scenarios/table1.json}"
shards_dir="$results/shards"
read -r -a extra <<<"${LAXRAY_BENCH_ARGS:-}"

if [[ "${1:-}" == "submit" ]]; then
  n="${2:-14}"
  mkdir -p "$shards_dir"
  jid=$(sbatch --parsable --array=0-$((n - 1)) "$0")
  mid=$(sbatch --parsable --dependency=afterok:"$jid" --job-name=laxray-table1-merge \
    --export=ALL,LAXRAY_STEP=merge,LAXRAY_SHARDS="$n" "$0")
  echo "submitted array job $jid ($n shards) and merge job $mid"
  exit 0
fi

if [[ "${LAXRAY_STEP:-shard}" == "merge" ]]; then
  n="${LAXRAY_SHARDS:?LAXRAY_SHARDS: the number of shards to merge}"
  files=()
  for ((i = 0; i < n; ++i)); do files+=("$shards_dir/table1.shard-$i-of-$n.json"); done
  "$build/laxray" merge "${files[@]}" -o "$results/table1.json" --markdown "$results/table1.md"
  exit 0
fi

i="${SLURM_ARRAY_TASK_ID:?not an array task: use 'submit' (see the comments above)}"
n="${SLURM_ARRAY_TASK_COUNT:?SLURM_ARRAY_TASK_COUNT is not set}"
mkdir -p "$shards_dir"
"$build/laxray" bench --config "$scenario" --shard "$i/$n" --threads "${SLURM_CPUS_PER_TASK:-1}" \
  --resume --quiet -o "$shards_dir/table1.shard-$i-of-$n.json" "${extra[@]}"
