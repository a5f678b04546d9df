#!/usr/bin/env bash
# The Snakemake workflow (workflow/Snakefile through tools/pipeline.sh) on the smoke profile.
#   workflow_test.sh BIN_DIR bad-config         a bad profile or config entry fails before any job, naming it
#   workflow_test.sh BIN_DIR parallel-resume    2 cores, two jobs at a time (each --threads 1), evaluations in 2
#                                               shards, against a run in the profile's two parts (DCUPRL_PART:
#                                               each part runs its own world's jobs and keeps its result files,
#                                               the parts' report names a missing part until both are there):
#                                               part 1 two jobs at a time, one evaluation a job, with an
#                                               rl_train job killed (SIGKILL) midway and rerun, part 2 serial:
#                                               same outputs, the rerun resumed;
#                                               then, as root, the same workflow through a single-node Slurm
#                                               cluster (tools/slurm_local.sh) with runs/ on a network file
#                                               system (sshfs, tests/workflow/sshfs_mount.sh; a local folder
#                                               where FUSE is missing): every job a finished Slurm job in
#                                               sacct, the outputs equal the local runs', the registry
#                                               folded from record files and whole
set -euo pipefail
bin=$(cd "$1" && pwd)
case_name=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "${TMPDIR:-/tmp}"
scratch=$(mktemp -d "${TMPDIR:-/tmp}/dcuprl_workflow_$case_name.XXXXXX")
cleanup() {  # a failed case keeps its folder for a look
  if [ "$failures" -eq 0 ]; then rm -rf "$scratch"; else echo "workflow_test.sh: outputs kept in $scratch" >&2; fi
}
trap cleanup EXIT
failures=0

fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
expect_in() {  # expect_in FILE TEXT WHAT
  grep -qF -- "$2" "$1" || fail "$3: '$2' not in the output:"$'\n'"$(tail -n 30 "$1")"
}

pipeline() {  # pipeline RUNS_DIR LOG [env assignments...] -- [snakemake options...]: the smoke pipeline
  local runs=$1 log=$2
  shift 2
  local envs=()
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do envs+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  env DCUPRL_BIN_DIR="$bin" DCUPRL_RUNS_DIR="$runs" "${envs[@]}" "$root/tools/pipeline.sh" smoke "$@" > "$log" 2>&1
}

# The outputs that are bit-identical whatever the parallelism: data, depth models, agents' networks and replay,
# learning curves, every episode (HDF5 files by their arrays). Not: wall times (eval.csv's last column,
# summary.json's seconds and rates, the report's timings), registry rows, logs, the HDF5 attributes that name
# paths and the build (the runs folders differ; `created_by` says -dirty once the checkout is edited), the
# evaluation shards (their merge is compared) and the parts' copies of results (parts/). The optimizer files
# (*_opt.pt) are compared too: they keep Adam's state by parameter position (depth_train/adam_file.h), not by
# memory address as LibTorch's own do.
fingerprint() {  # fingerprint OUT: one line per deterministic output
  (cd "$1" && find . -type f \( -name '*.pt' -o -name 'episodes.csv' -o -name 'state.json' -o -name 'eval.txt' \
      -o -name 'samples.png' \) -not -path './report/*' -not -path './eval/*' -not -path './parts/*' | sort | xargs sha256sum)
  (cd "$1" && for f in $(find . -name '*.h5' -not -path '*.shards/*' | sort); do
    echo "$f $(h5dump -A 0 -m '%.17g' "$f" | tail -n +2 | sha256sum)"
  done)
  (cd "$1" && for f in $(find rl -name eval.csv | sort); do
    echo "$f $(sed 's/,[^,]*$//' "$f" | sha256sum)"
  done)
  (cd "$1" && for f in $(find eval -name summary.json -not -path '*.shards/*' | sort); do
    echo "$f $(python3 -c 'import json, sys; print(json.dumps(json.load(open(sys.argv[1]))["stats"], sort_keys=True))' "$f")"
  done)
}

expect_same_outputs() {  # expect_same_outputs OUT_A OUT_B WHAT
  fingerprint "$1" > "$scratch/a.txt"
  fingerprint "$2" > "$scratch/b.txt"
  local n
  n=$(wc -l < "$scratch/a.txt")
  [ "$n" -ge 60 ] || fail "$3: only $n outputs fingerprinted"
  diff "$scratch/a.txt" "$scratch/b.txt" > "$scratch/diff.txt" || fail "$3: outputs differ:"$'\n'"$(head -n 20 "$scratch/diff.txt")"
}

expect_complete() {  # expect_complete OUT LOG: every stage ran, the report lists the 22 evaluations
  local out=$1 log=$2
  for f in sequences.h5 pretrain_sequences.h5 heldout_sequences.h5 sequences_inspect.txt depth/pretrain.pt \
           depth/finetune.pt depth/eval.txt report/index.html report/summary.md timings.csv; do
    [ -s "$out/$f" ] || fail "$out/$f missing after the workflow"
  done
  local agents evaluations
  agents=$(find "$out/rl" -maxdepth 2 -name '*.txt' | wc -l)
  evaluations=$(find "$out/eval" -mindepth 3 -maxdepth 3 -name summary.json | wc -l)
  [ "$agents" -eq 10 ] || fail "$out: $agents agents trained, expected 10 (5 on each world)"
  [ "$evaluations" -eq 22 ] || fail "$out: $evaluations evaluations, expected 22 (8 agent, 3 baseline on each world)"
  expect_in "$out/logs/report.log" "(22 evaluations," "the report"  # shards merged count once
  expect_in "$log" "pipeline (smoke) produced" "the pipeline's last words"
}

expect_part_one() {  # expect_part_one OUT LOG: part 1 ran its world's jobs only and kept its result files
  local out=$1 log=$2 part1=$1/parts/part1
  [ -s "$part1/manifest.json" ] || fail "part 1 left no manifest.json"
  [ ! -e "$out/rl/stage2" ] || fail "part 1 trained agents on stage2 (part 2's world)"
  [ ! -e "$out/report" ] || fail "part 1 wrote the whole run's report"
  local summaries curves
  summaries=$(find "$part1/eval" -name summary.json | wc -l)
  [ "$summaries" -eq 11 ] || fail "part 1 kept $summaries evaluation summaries, expected 11 (8 agent, 3 baseline on stage1)"
  curves=$(find "$part1/rl" -name eval.csv | wc -l)
  [ "$curves" -eq 5 ] || fail "part 1 kept $curves learning curves, expected 5 (the stage1 agents)"
  python3 - "$part1/manifest.json" <<'PY' || fail "part 1's manifest"
import json, sys
m = json.load(open(sys.argv[1]))
assert m["format"] == "dcuprl.results_part" and m["part"] == 1 and len(m["plan"]) == 2, m
assert m["wall_s"] > 0 and m["job_s"] > 0 and len(m["depth_model_sha256"]) == 64, m
assert sorted(m["evaluations"]) == sorted(set(m["evaluations"])) and len(m["evaluations"]) == 11, m["evaluations"]
# Two sittings: the one whose rl_train job was killed, ended at its jobs' last log write, and the rerun.
s = m["sittings"]
assert [x["ended_by"] for x in s] == ["interrupt", "manifest"] and m["started"] == s[0]["started"], s
assert s[0]["started"] <= s[0]["finished"] <= s[1]["started"] <= s[1]["finished"] == m["finished"], s
def seconds(t):
    import datetime
    return datetime.datetime.strptime(t, "%Y-%m-%dT%H:%M:%SZ").timestamp()
assert abs(m["wall_s"] - sum(seconds(x["finished"]) - seconds(x["started"]) for x in s)) < 1e-6, (m["wall_s"], s)
PY
  expect_in "$out/parts/report/summary.md" "part 2 of 2 (stage2 seed 1) is missing" "the report of part 1 alone"
  expect_in "$log" "pipeline (smoke, part 1) produced" "part 1's last words"
}

expect_part_two() {  # expect_part_two OUT LOG: part 2 ran none of part 1's jobs; the parts' report is whole
  local out=$1 log=$2
  [ -s "$out/parts/part2/manifest.json" ] || fail "part 2 left no manifest.json"
  if grep -qE "output: .*/(rl|eval)/stage1/|output: .*/depth/finetune.pt" "$log"; then
    fail "part 2 ran jobs of part 1 again"
  fi
  if grep -q "is missing" "$out/parts/report/summary.md"; then fail "both parts there, the report still names one missing"; fi
}

max_concurrent_jobs() {  # max_concurrent_jobs LOG: most jobs snakemake had running at once
  awk '/^(local)?rule [a-z_0-9]+:$/ { if ($0 !~ /rule all:/) { n++; if (n > m) m = n } }
       /^Finished job [0-9]+\./ { n-- } END { print m + 0 }' "$1"
}

case "$case_name" in
  bad-config)
    runs=$scratch/runs
    if env DCUPRL_BIN_DIR="$bin" DCUPRL_RUNS_DIR="$runs" "$root/tools/pipeline.sh" nosuch > "$scratch/log" 2>&1; then
      fail "an unknown profile was accepted"
    fi
    expect_in "$scratch/log" "workflow config entry 'profile': 'nosuch' is not a profile" "bad profile"
    for bad in "DCUPRL_SEEDS=1 x|'seeds': 'x' is not an integer" "DCUPRL_SEEDS=2 2|'seeds': '2 2' repeats a seed" \
               "DCUPRL_EVAL_SHARDS=0|'eval_shards': '0' is not a positive integer" \
               "DCUPRL_JOB_THREADS=two|'threads': 'two' is not an integer" \
               "DCUPRL_AGENT_THREADS=0|'agent_threads': '0' is not a positive integer" \
               "DCUPRL_DEVICE=tpu|'device': 'tpu' is neither cpu nor cuda" \
               "DCUPRL_PART=3|'part': '3': profile smoke has 2 parts" "DCUPRL_PART=x|'part': 'x' is not an integer" \
               "DCUPRL_SET=depth.stride=2|'set': 'depth.stride=2': expected rl.KEY=VALUE" \
               "DCUPRL_BIN_DIR=$scratch|'bin': $scratch/collect is not an executable"; do
      setting=${bad%%|*} message=${bad#*|}
      if env DCUPRL_BIN_DIR="$bin" DCUPRL_RUNS_DIR="$runs" "$setting" "$root/tools/pipeline.sh" smoke > "$scratch/log" 2>&1; then
        fail "$setting was accepted"
      fi
      expect_in "$scratch/log" "workflow config entry $message" "$setting"
    done
    if snakemake -s "$root/workflow/Snakefile" --directory "$root" -n --config profile=smoke bin="$bin" \
         runs="$runs" sed=3 > "$scratch/log" 2>&1; then
      fail "an unknown config entry was accepted"
    fi
    expect_in "$scratch/log" "workflow config entry 'sed': unknown" "unknown entry"
    # A bad value in a profile is named by the profile's file and key (a copy of the workflow and profiles).
    mkdir -p "$scratch/tree/workflow" "$scratch/tree/assets"
    cp "$root/workflow/Snakefile" "$scratch/tree/workflow/" && cp -r "$root/assets/configs" "$scratch/tree/assets/"
    sed -i 's/^pipeline:.*/&\n  agent_threads: 0/' "$scratch/tree/assets/configs/smoke.yaml"
    if snakemake -s "$scratch/tree/workflow/Snakefile" --directory "$scratch/tree" -n --config profile=smoke bin="$bin" \
         runs="$runs" > "$scratch/log" 2>&1; then
      fail "a profile's pipeline.agent_threads: 0 was accepted"
    fi
    expect_in "$scratch/log" "smoke.yaml: pipeline.agent_threads: expected a positive integer, found 0" "profile agent_threads"
    [ ! -e "$runs" ] || fail "a failed configuration left $runs behind (a job started)"
    # A lever's settings (DCUPRL_SET) reach every rl_train command (a dry run prints them) and nothing else;
    # DCUPRL_AGENT_THREADS is the rl_train and evaluate jobs' --threads, the others keep DCUPRL_JOB_THREADS.
    env DCUPRL_BIN_DIR="$bin" DCUPRL_RUNS_DIR="$runs" DCUPRL_SET="rl.reset_every=5 rl.critic_layernorm=true" \
      DCUPRL_AGENT_THREADS=1 "$root/tools/pipeline.sh" smoke -n -p > "$scratch/log" 2>&1 || fail "a dry run with DCUPRL_SET failed"
    [ "$(grep -c '/rl_train .*--resume --set rl.reset_every=5 --set rl.critic_layernorm=true' "$scratch/log")" -ge 2 ] ||
      fail "DCUPRL_SET not in the rl_train commands:"$'\n'"$(grep rl_train "$scratch/log" | head -n 3)"
    if grep -v '/rl_train ' "$scratch/log" | grep -q 'rl.reset_every'; then fail "DCUPRL_SET reached a job other than rl_train"; fi
    [ "$(grep -cE '/(rl_train|evaluate run) .*--threads 1 ' "$scratch/log")" -ge 4 ] &&
      ! grep -E '/(rl_train|evaluate run) ' "$scratch/log" | grep -q -- '--threads 2 ' &&
      grep -E '/depth_train (pretrain|finetune) ' "$scratch/log" | grep -q -- '--threads 2 ' ||
      fail "DCUPRL_AGENT_THREADS=1 is not the agents' --threads alone:"$'\n'"$(grep -E 'threads' "$scratch/log" | head -n 6)"
    [ ! -e "$runs" ] || fail "a dry run left $runs behind"
    ;;

  parallel-resume)
    # Two jobs at a time, each evaluation in 2 shards + a merge: the same episodes as one run.
    pipeline "$scratch/parallel" "$scratch/parallel.log" DCUPRL_CORES=2 DCUPRL_JOB_THREADS=1 DCUPRL_EVAL_SHARDS=2 ||
      fail "the 2-core workflow failed:"$'\n'"$(tail -n 40 "$scratch/parallel.log")"
    expect_complete "$scratch/parallel/smoke" "$scratch/parallel.log"
    concurrent=$(max_concurrent_jobs "$scratch/parallel.log")
    [ "$concurrent" -ge 2 ] || fail "on 2 cores with 1 thread a job, at most $concurrent job ran at a time"

    # In the profile's two parts (DCUPRL_PART): part 1 (the data, depth and stage1) two jobs at a time with
    # the first agent that has written a checkpoint killed outright while it trains, part 2 (stage2) one job
    # at a time, so that its jobs meet the parallel run's in another order; then the whole run, which finds
    # only the report to do.
    in_parts=$scratch/in_parts
    out=$in_parts/smoke
    pipeline "$in_parts" "$scratch/in_parts1.log" DCUPRL_CORES=2 DCUPRL_JOB_THREADS=1 DCUPRL_PART=1 &
    workflow=$!
    killed=""
    while kill -0 "$workflow" 2>/dev/null && [ -z "$killed" ]; do
      for pid in $(pgrep -f "/rl_train .*--out $in_parts/smoke/rl/" || true); do
        agent=$(tr '\0' '\n' < "/proc/$pid/cmdline" 2>/dev/null | grep -A1 -x -- --out | tail -n 1 || true)
        if [ -n "$agent" ] && [ -f "$agent/checkpoint/state.json" ]; then
          kill -KILL "$pid" 2>/dev/null && killed=$agent && break
        fi
      done
      sleep 0.02
    done
    if wait "$workflow"; then first_status=0; else first_status=$?; fi
    [ -n "$killed" ] || fail "no rl_train job was caught between its first checkpoint and its end"
    [ "$first_status" -ne 0 ] || fail "the workflow succeeded although its rl_train job was killed"
    [ ! -e "$killed.txt" ] || fail "$killed.txt (the job's output) exists after its job was killed"
    pipeline "$in_parts" "$scratch/in_parts2.log" DCUPRL_CORES=2 DCUPRL_JOB_THREADS=1 DCUPRL_PART=1 ||
      fail "part 1's rerun after the kill failed:"$'\n'"$(tail -n 40 "$scratch/in_parts2.log")"
    expect_in "$scratch/in_parts2.log" "resuming $killed at step" "the rerun of the killed job"
    expect_part_one "$out" "$scratch/in_parts2.log"
    pipeline "$in_parts" "$scratch/in_parts3.log" DCUPRL_CORES=1 DCUPRL_JOB_THREADS=1 DCUPRL_PART=2 ||
      fail "part 2 failed:"$'\n'"$(tail -n 40 "$scratch/in_parts3.log")"
    expect_part_two "$out" "$scratch/in_parts3.log"
    pipeline "$in_parts" "$scratch/in_parts4.log" DCUPRL_CORES=1 DCUPRL_JOB_THREADS=1 ||
      fail "the whole run after its parts failed:"$'\n'"$(tail -n 40 "$scratch/in_parts4.log")"
    if grep -qE '^(local)?rule (collect|depth|rl_train|evaluate)[a-z_0-9]*:$' "$scratch/in_parts4.log"; then
      fail "the whole run after both parts ran a part's job again"
    fi
    expect_complete "$out" "$scratch/in_parts4.log"
    expect_same_outputs "$scratch/parallel/smoke" "$out" "2 jobs at a time vs in two parts with a kill and a resume"
    # The kept parts alone, elsewhere: their report.
    cp -r "$out/parts/part1" "$out/parts/part2" "$scratch/"
    "$bin/evaluate" aggregate "$scratch/part1" "$scratch/part2" --out "$scratch/kept_report" > "$scratch/aggregate.log" 2>&1 ||
      fail "evaluate aggregate of the kept parts failed:"$'\n'"$(cat "$scratch/aggregate.log")"
    expect_in "$scratch/kept_report/summary.md" "Parts present: 2 of 2" "the kept parts' report"
    # A finished workflow rerun runs the report only.
    pipeline "$in_parts" "$scratch/in_parts5.log" DCUPRL_CORES=1 DCUPRL_JOB_THREADS=1 || fail "the rerun of the finished run failed"
    ran=$(grep -cE '^(local)?rule [a-z_0-9]+:$' "$scratch/in_parts5.log" || true)
    [ "$ran" -eq 2 ] || fail "a rerun of a finished workflow ran $ran rules, expected 2 (report, all)"
    if [ "$(id -u)" -ne 0 ]; then
      echo "workflow_test.sh: the Slurm part skipped: the single-node cluster needs root"
    else
      export DCUPRL_SLURM_DIR=$scratch/slurm
      export USER=${USER:-$(id -un)}
      . "$root/tests/workflow/sshfs_mount.sh"
      slurm_runs=$scratch/slurm_runs
      if why=$(sshfs_missing); then
        echo "workflow_test.sh: the Slurm run's runs/ on a local folder: $why"
      elif sshfs_mount "$scratch/export" "$scratch/shared" "$scratch"; then
        slurm_runs=$scratch/shared/slurm_runs
      else
        echo "workflow_test.sh: the Slurm run's runs/ on a local folder: sshfs cannot mount here: $(tail -n 3 "$scratch/sshfs.log")"
      fi
      trap '"$root/tools/slurm_local.sh" stop; sshfs_unmount "$scratch/shared"; cleanup' EXIT
      eval "$("$root/tools/slurm_local.sh" start)"
      # Polled every second (Snakemake's default for Slurm is every 33 s, kind to a real cluster's sacct).
      pipeline "$slurm_runs" "$scratch/slurm.log" DCUPRL_JOB_THREADS=1 -- --slurm --jobs 4 \
        --max-status-checks-per-second 1 || fail "the workflow on Slurm failed:"$'\n'"$(tail -n 40 "$scratch/slurm.log")"
      expect_complete "$slurm_runs/smoke" "$scratch/slurm.log"
      if [ "$slurm_runs" != "$scratch/slurm_runs" ]; then
        # Every job recorded into a file of its own; the report's fold wrote them into the registry, whole.
        expect_in "$slurm_runs/smoke/logs/rl_train_stage1_depth_cuprl.log" "records mode" "the registry mode on the mount"
        "$bin/registry" check --registry "$slurm_runs/registry.sqlite" > "$scratch/registry_check.txt" 2>&1 ||
          fail "registry check on the mount:"$'\n'"$(cat "$scratch/registry_check.txt")"
        expect_in "$scratch/registry_check.txt" "0 record lines not yet in the file" "the fold of the Slurm run's records"
      fi
      # Every job but the local rule `all` went through sbatch and finished there.
      submitted=$(grep -oE 'submitted with SLURM jobid [0-9]+' "$scratch/slurm.log" | awk '{print $NF}' | sort -u)
      jobs=$(echo "$submitted" | grep -c . || true)
      [ "$jobs" -eq 40 ] || fail "$jobs jobs submitted to Slurm, expected 40 (every job but the local rule all)"
      for id in $submitted; do
        state=$(sacct -X -n -P -j "$id" --format=State | head -n 1)
        [ "$state" = COMPLETED ] || fail "Slurm job $id is '$state' in sacct, not COMPLETED"
      done
      expect_same_outputs "$scratch/parallel/smoke" "$slurm_runs/smoke" "Slurm (runs/ on sshfs) vs local"
    fi
    ;;

  *) echo "workflow_test.sh: unknown case $case_name" >&2; exit 2 ;;
esac

if [ "$failures" -gt 0 ]; then
  echo "workflow_test.sh $case_name: $failures failure(s)" >&2
  exit 1
fi
echo "workflow_test.sh $case_name: passed"
