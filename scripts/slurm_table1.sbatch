#!/usr/bin/env bash
#SBATCH --job-name=laxray-table1
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=00:30:00
#SBATCH --output=out/slurm-table1/logs/%x-%A_%a.out
#
# Table I on a Slurm cluster: a job array runs one shard of scenarios/table1.json per array task
# (laxray bench --shard i/n), then a merge job combines the shards into table1.json and
# table1.md, which equal a single-machine run apart from "timing". A shard holds every policy's
# rollouts of its scenes (scene units are dealt round-robin), so shards are balanced and each
# scene is generated once. Tested end to end on a real single-node Slurm by scripts/test-slurm.
#
# Usage, from the repository root on the login node, after scripts/setup has built build/laxray:
#   scripts/slurm_table1.sbatch submit [SHARDS]  # default 14: the array, then a merge job that
#                                                # runs after it whatever its outcome
#   scripts/slurm_table1.sbatch resume           # after a failed, cancelled or pre-empted task:
#                                                # resubmits only the shards that are missing or
#                                                # unfinished, and a merge job after them
#   scripts/slurm_table1.sbatch merge            # merge here (what the merge job runs)
#   scripts/slurm_table1.sbatch init [SHARDS]    # only write the run record (for shard/merge)
#   scripts/slurm_table1.sbatch shard I          # run shard I here (what array task I runs)
# A run lives in one folder, RUN_DIR (default out/slurm-table1, ignored by git): run.env (the
# run record: shard count, scenario, bench flags, sbatch options; every step reads it), jobs
# (the job ids submitted), shards/, logs/, and the merged <scenario>.{json,md}. Rerun shards
# with `resume` only: it submits them with the run's log folder and saved sbatch options (a
# bare `sbatch --array=...` of this file would not). Shards checkpoint into their file and run
# with --resume, so a resubmitted shard keeps its finished rollouts; a shard stopped by SIGTERM
# (pre-empted, or out of time) writes its checkpoint before it exits. The merge refuses an
# incomplete set and names the missing or unfinished shards. The record names the run folder
# by nothing but RUN_DIR, so a copied run folder is a run of its own.
#
# env, read by submit / init and kept in the run record:
#   RESULTS_DIR   where the merged files go (default: RUN_DIR; RESULTS_DIR=results to replace
#                 the committed results/table1.{json,md})
#   SCENARIO      protocol (default scenarios/table1.json)
#   BUILD_DIR     build folder holding laxray (default build)
#   LAXRAY_BENCH_ARGS          extra bench flags, e.g. "--scenes 5"
#   LAXRAY_CHECKPOINT_SECONDS  bench --checkpoint-seconds (default 30; 0: after every scene)
#   LAXRAY_SBATCH_ARGS         extra sbatch options for every job, e.g. "--partition=short"
# Paths are relative to the repository root (the jobs run there).
set -euo pipefail

# the repository root: beside this script, or, for a job (Slurm runs a spool copy of it), the
# folder it was submitted from (the verbs submit from the root)
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ -f "$here/scripts/slurm_table1.sbatch" ]]; then
  cd "$here"
else
  cd "${SLURM_SUBMIT_DIR:?not run from the repository and not a Slurm job}"
fi
self=scripts/slurm_table1.sbatch
run="${RUN_DIR:-out/slurm-table1}"
record="$run/run.env"

die() {
  echo "slurm_table1: $*" >&2
  exit 1
}

# the command that resumes this run (RUN_DIR named when it is not the default)
resume_command() {
  if [[ "$run" != out/slurm-table1 ]]; then
    printf 'RUN_DIR=%q %s resume' "$run" "$self"
  else
    printf '%s resume' "$self"
  fi
}

# write the run record from the environment (refuses to reuse a folder that holds a run)
init_run() {
  local n="$1"
  [[ "$n" =~ ^[1-9][0-9]{0,4}$ ]] || die "SHARDS must be a positive integer (got \"$n\")"
  [[ -e "$record" ]] &&
    die "$run already holds a run ($record): '$(resume_command)', or remove $run, or set RUN_DIR"
  local scenario="${SCENARIO:-scenarios/table1.json}" build="${BUILD_DIR:-build}"
  [[ -f "$scenario" ]] || die "SCENARIO $scenario: no such file"
  [[ -x "$build/laxray" ]] || die "$build/laxray not found: run scripts/setup first"
  mkdir -p "$run/shards" "$run/logs"
  {
    printf 'shards=%q\n' "$n"
    printf 'scenario=%q\n' "$scenario"
    printf 'build=%q\n' "$build"
    # empty: the run's own folder, whatever RUN_DIR it is found under later
    printf 'results=%q\n' "${RESULTS_DIR:-}"
    printf 'bench_args=%q\n' "${LAXRAY_BENCH_ARGS:-}"
    printf 'checkpoint_seconds=%q\n' "${LAXRAY_CHECKPOINT_SECONDS:-30}"
    printf 'sbatch_args=%q\n' "${LAXRAY_SBATCH_ARGS:-}"
  } >"$record.tmp"
  mv "$record.tmp" "$record"
}

load_run() {
  [[ -f "$record" ]] ||
    die "no run record $record: submit with '$self submit SHARDS' (RUN_DIR: the run's folder)"
  shards="" scenario="" build="" results="" bench_args="" checkpoint_seconds="" sbatch_args=""
  # shellcheck disable=SC1090
  source "$record"
  results="${results:-$run}"
  name="$(basename "$scenario" .json)"
  read -r -a sbatch_extra <<<"$sbatch_args"
}

shard_file() { echo "$run/shards/$name.shard-$1-of-$shards.json"; }

# a shard is done when its file is a finished result (a checkpoint says "complete": false)
shard_done() { [[ -f "$(shard_file "$1")" ]] && grep -q '^  "complete": true,$' "$(shard_file "$1")"; }

# the shards that are not done, and why: "1 (unfinished checkpoint)", "3 (missing)"
not_done() {
  local i
  for ((i = 0; i < shards; ++i)); do
    if shard_done "$i"; then continue; fi
    if [[ -f "$(shard_file "$i")" ]]; then echo "$i (unfinished checkpoint)"; else echo "$i (missing)"; fi
  done
}

# array tasks of this run still pending, running or requeued (to run again): lines
# "ARRAY_JOB_ID TASK_INDEX"; a cancelled task that is still completing is not one of them
active_tasks() {
  [[ -f "$run/jobs" ]] || return 0
  local ids
  ids=$(awk '$1 == "array" {printf "%s ", $2}' "$run/jobs")
  [[ -n "$ids" ]] || return 0
  squeue -h -r -t PD,CF,R,S,ST,RQ,RH,RF,RS -o '%F %K' | awk -v ids="$ids" \
    'BEGIN { n = split(ids, a, " "); for (k = 1; k <= n; ++k) want[a[k]] = 1 } ($1 in want)'
}

# submit the array for the given index list, then a merge job after it and after `after`
submit_jobs() {
  local indices="$1" after="$2" jid mid
  jid=$(RUN_DIR="$run" sbatch --parsable --array="$indices" --job-name=laxray-table1 \
    --output="$run/logs/shard-%a-job%A.out" "${sbatch_extra[@]}" "$self")
  jid="${jid%%;*}"
  echo "array $jid $indices" >>"$run/jobs"
  mid=$(RUN_DIR="$run" LAXRAY_STEP=merge sbatch --parsable --job-name=laxray-table1-merge \
    --cpus-per-task=1 --dependency="afterany:$jid$after" --output="$run/logs/merge-job%j.out" \
    "${sbatch_extra[@]}" "$self")
  mid="${mid%%;*}"
  echo "merge $mid" >>"$run/jobs"
  echo "submitted array job $jid (shards $indices of $shards) and merge job $mid (after it," \
    "whatever its outcome); logs in $run/logs"
}

verb="${1:-}"
[[ "${LAXRAY_STEP:-}" == "merge" ]] && verb=merge

case "$verb" in
  submit)
    init_run "${2:-14}"
    load_run
    submit_jobs "0-$((shards - 1))" ""
    ;;
  init)
    init_run "${2:-14}"
    echo "run record $record: ${2:-14} shards"
    ;;
  resume)
    load_run
    # shards still queued or running are left to finish: the new merge waits for them too
    active=$(active_tasks)
    after=""
    while read -r j; do [[ -z "$j" ]] || after+=":$j"; done < <(awk '{print $1}' <<<"$active" | sort -u)
    todo=()
    while read -r i _; do
      [[ -n "$i" ]] || continue
      if awk -v i="$i" '$2 == i {found = 1} END {exit !found}' <<<"$active"; then
        echo "shard $i is still queued or running: left as it is"
      else
        todo+=("$i")
      fi
    done < <(not_done)
    # a merge job still waiting for the old array is replaced by the new one
    if [[ -f "$run/jobs" ]]; then
      while read -r m; do
        if [[ "$(squeue -h -j "$m" -o %T 2>/dev/null || true)" == "PENDING" ]]; then
          scancel "$m"
          echo "cancelled the waiting merge job $m"
        fi
      done < <(awk '$1 == "merge" {print $2}' "$run/jobs")
    fi
    if ((${#todo[@]} == 0)); then
      if [[ -z "$after" ]]; then
        echo "all $shards shards are complete: run '$self merge' (RUN_DIR=$run)"
        exit 0
      fi
      mid=$(RUN_DIR="$run" LAXRAY_STEP=merge sbatch --parsable --job-name=laxray-table1-merge \
        --cpus-per-task=1 --dependency="afterany${after}" --output="$run/logs/merge-job%j.out" \
        "${sbatch_extra[@]}" "$self")
      echo "merge ${mid%%;*}" >>"$run/jobs"
      echo "nothing to resubmit; merge job ${mid%%;*} waits for the running shards"
      exit 0
    fi
    list=$(IFS=,; echo "${todo[*]}")
    submit_jobs "$list" "$after"
    ;;
  merge)
    load_run
    mapfile -t missing < <(not_done)
    if ((${#missing[@]} > 0)); then
      printf -v list '%s, ' "${missing[@]}"
      die "cannot merge $run: ${#missing[@]} of $shards shards are not done: ${list%, };" \
        "resubmit them with '$(resume_command)'"
    fi
    files=()
    for ((i = 0; i < shards; ++i)); do files+=("$(shard_file "$i")"); done
    mkdir -p "$results"
    "$build/laxray" merge "${files[@]}" -o "$results/$name.json" --markdown "$results/$name.md"
    ;;
  shard | "")
    # the array task's index; the shard count is the run's, never SLURM_ARRAY_TASK_COUNT (an
    # array of one resubmitted task has a count of 1)
    if [[ "$verb" == shard ]]; then
      i="${2:?usage: $self shard I}"
    else
      [[ -n "${SLURM_ARRAY_TASK_ID:-}" ]] ||
        die "not an array task: use '$self submit SHARDS' (see the comments at its top)"
      i="$SLURM_ARRAY_TASK_ID"
    fi
    load_run
    if ! [[ "$i" =~ ^[0-9]+$ ]] || ((i >= shards)); then
      die "shard $i is not one of 0..$((shards - 1)) (the run has $shards shards)"
    fi
    read -r -a extra <<<"$bench_args"
    mkdir -p "$run/shards"
    # exec: the bench is the task's process, so Slurm's SIGTERM (pre-emption, time limit)
    # reaches it and it checkpoints before it exits
    exec "$build/laxray" bench --config "$scenario" --shard "$i/$shards" \
      --threads "${SLURM_CPUS_PER_TASK:-1}" --checkpoint-seconds "$checkpoint_seconds" \
      --resume --quiet -o "$(shard_file "$i")" "${extra[@]}"
    ;;
  *)
    die "unknown verb \"$verb\" (submit, resume, merge, init, shard; see the comments above)"
    ;;
esac
