#!/usr/bin/env bash
# The main job: the whole pipeline on the shipped worlds, run by the Snakemake workflow in workflow/Snakefile
# on all local cores. Idempotent and resumable: rerunning it after an interrupt continues where it stopped
# (every job resumes from its blocks or checkpoints); rerunning it after it finished only writes the report again.
#   tools/pipeline.sh [quick|compare|paper|smoke] [snakemake options...]   (default quick; outputs in runs/<profile>/)
# e.g. tools/pipeline.sh paper --slurm --jobs 24 (a Slurm cluster, README), tools/pipeline.sh quick -n (dry run).
# Stages: collect (stage1 random-flight sequences, procedural pretraining worlds, a held-out stage1 set) ->
# depth_train pretrain -> finetune -> eval -> rl_train (one job per agent) -> evaluate run (each agent and the
# random/circle/stationary baselines on its world, DCUPRL_EVAL_SHARDS shards each) -> evaluate report.
# Environment: DCUPRL_SEEDS (training seeds; default the profile's pipeline.seeds: "1", paper and compare
# "1 2 3"; agents of seeds after the first get a _seed<N> suffix), DCUPRL_EVAL_SEED (default 7), DCUPRL_RUNS_DIR
# (default runs), DCUPRL_CORES (default nproc), DCUPRL_JOB_THREADS (each job's --threads, default 2; results
# are bit-identical for a given value whatever the cores and the order of jobs), DCUPRL_AGENT_THREADS (the
# rl_train and evaluate jobs' --threads: default the profile's pipeline.agent_threads, else DCUPRL_JOB_THREADS),
# DCUPRL_EVAL_SHARDS (default 1), DCUPRL_DEVICE (cpu|cuda), DCUPRL_PART (N: only part N of the profile's
# pipeline.parts, its result files kept in <runs>/<profile>/parts/partN/ and the report of the parts there in
# parts/report/),
# DCUPRL_SET ("rl.KEY=VALUE ...": on top of the profile for every rl_train job, a lever to measure over seeds;
# give it a DCUPRL_RUNS_DIR of its own), DCUPRL_BIN_DIR (use these binaries: no setup, no build; the tests use it).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
profile=quick
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then profile=$1; shift; fi
runs=${DCUPRL_RUNS_DIR:-runs}
out=$runs/$profile

if [ -n "${DCUPRL_BIN_DIR:-}" ]; then
  bin=$DCUPRL_BIN_DIR
else
  tools/setup.sh >&2
  bin=$(tools/build.sh)
fi
config=(profile="$profile" runs="$runs" bin="$bin" threads="${DCUPRL_JOB_THREADS:-2}"
        eval_seed="${DCUPRL_EVAL_SEED:-7}" eval_shards="${DCUPRL_EVAL_SHARDS:-1}" device="${DCUPRL_DEVICE:-cpu}"
        started="$(date -u +%Y-%m-%dT%H:%M:%SZ)")
[ -n "${DCUPRL_AGENT_THREADS:-}" ] && config+=(agent_threads="$DCUPRL_AGENT_THREADS")
[ -n "${DCUPRL_SEEDS:-}" ] && config+=(seeds="$DCUPRL_SEEDS")
[ -n "${DCUPRL_PART:-}" ] && config+=(part="$DCUPRL_PART")
[ -n "${DCUPRL_SET:-}" ] && config+=(set="$DCUPRL_SET")
# A workflow killed outright (not with Ctrl-C) leaves its lock; with no workflow of this folder running, it is stale.
if ! pgrep -f "snakemake.*--directory $root( |$)" >/dev/null; then
  snakemake -s workflow/Snakefile --directory "$root" --unlock --config "${config[@]}" >/dev/null 2>&1 || true
fi
# Run locally, jobs side by side only as far as memory (90 % of this machine's) and GPUs allow; on a cluster
# the scheduler places them.
local_limits=()
case " $* " in
  *" --slurm "*) ;;
  *) local_limits=(--resources mem_mb="$(awk '/MemTotal/ {printf "%d", $2 / 1024 * 0.9}' /proc/meminfo)"
                   gpu="$(nvidia-smi -L 2>/dev/null | grep -c '^GPU' || true)") ;;
esac
# --rerun-incomplete: an interrupted job reruns (and resumes); --rerun-triggers mtime: a job reruns when an
# input is newer, not when the Snakefile's text changes; the report is written again on every run (a part's
# run writes its part's files instead: forcing the report would pull in every other part's jobs).
forced=(--forcerun report)
[ -n "${DCUPRL_PART:-}" ] && forced=()
start=$SECONDS
snakemake -s workflow/Snakefile --directory "$root" --cores "${DCUPRL_CORES:-$(nproc)}" "${local_limits[@]}" \
  --rerun-incomplete --rerun-triggers mtime "${forced[@]}" --config "${config[@]}" "$@"
case " $* " in *" -n "*|*" --dry-run "*|*" --dryrun "*|*" --unlock "*|*" --dag "*|*" --rulegraph "*) exit 0 ;; esac

if [ -n "${DCUPRL_PART:-}" ]; then
  echo
  echo "pipeline ($profile, part $DCUPRL_PART) produced $out/parts/part$DCUPRL_PART/ (keep it: cp -r it to docs/results/$profile/)"
  echo "  and $out/parts/report/ (the report of the parts in $out/parts). The workflow took $((SECONDS - start)) s."
  exit 0
fi
echo
echo "pipeline ($profile) produced:"
echo "  $out/report/index.html   the report: tables, learning curves, trajectory maps, depth quality, every run"
echo "  $out/report/summary.md   the same tables in Markdown"
echo "  $out/depth/finetune.pt   the depth model (metric scale inside); $out/depth/eval.txt its metrics"
echo "  $out/rl/<world>/<method>/   agents: checkpoint/ (last), best/, eval.csv (learning curve), episodes.csv"
echo "  $out/eval/<world>/<policy>/ episodes.h5 (every episode), summary.json"
echo "  $out/logs/<job>.log   each job's messages; $out/timings.csv wall seconds and peak memory per job"
echo "  $runs/registry.sqlite (sqlite3 $runs/registry.sqlite 'select id, stage, name, status from runs')"
echo "Wall time and peak memory per job:"
column -t -s, "$out/timings.csv" 2>/dev/null || cat "$out/timings.csv"
echo "The workflow took $((SECONDS - start)) s. Open the report: xdg-open $out/report/index.html"
