#!/usr/bin/env bash
# The main job: the whole pipeline on the shipped worlds. Idempotent and resumable: rerunning it after an
# interrupt continues where it stopped; rerunning it after it finished only checks the outputs (and writes
# the report again).
#   tools/pipeline.sh [quick|compare|paper|smoke]   (default quick; outputs in runs/<profile>/)
# Stages: collect (stage1 random-flight sequences, procedural pretraining worlds, a held-out stage1 set) ->
# depth_train pretrain -> finetune -> eval -> rl_train (the profile's methods and worlds, below) -> evaluate
# run (each agent and the random/circle/stationary baselines on its world) -> evaluate report.
# Environment: DCUPRL_SEEDS (training seeds; default "1", paper "1 2 3"; agents of seeds after the first get
# a _seed<N> suffix), DCUPRL_EVAL_SEED (default 7), DCUPRL_RUNS_DIR (default runs), DCUPRL_BIN_DIR (use these
# binaries: no setup, no build; the tests use it).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
profile=${1:-quick}
config=assets/configs/$profile.yaml
[ -f "$config" ] || { echo "pipeline.sh: no profile '$profile' ($config missing)" >&2; exit 2; }
runs=${DCUPRL_RUNS_DIR:-runs}
out=$runs/$profile
registry=$runs/registry.sqlite
case "$profile" in paper|compare) seeds=(${DCUPRL_SEEDS:-1 2 3}) ;; *) seeds=(${DCUPRL_SEEDS:-1}) ;; esac
seed=${seeds[0]}  # data and depth network
agent_name() { [ "$2" = "$seed" ] && echo "$1" || echo "$1_seed$2"; }  # agent_name METHOD SEED
eval_seed=${DCUPRL_EVAL_SEED:-7}
# What each profile trains: quick only Depth-CUPRL on stage1, on the network's depth and on ground truth
# (what fits 45 minutes on 2 cores while it learns); compare and paper the four methods on both worlds, plus
# Depth-CUPRL on ground-truth depth (the upper bound, agent depth_cuprl_groundtruth); smoke all of that, as
# a check of every stage.
case "$profile" in
  quick) worlds=(stage1); methods=(depth_cuprl); groundtruth_bound=yes ;;
  smoke) worlds=(stage1 stage2); methods=(depth_cuprl curl_depth curl_rgb sac_cnn_prio); groundtruth_bound=yes ;;
  *)     worlds=(stage1 stage2); methods=(depth_cuprl curl_depth curl_rgb sac_cnn_prio); groundtruth_bound=yes ;;
esac
agents=("${methods[@]}")
[ "$groundtruth_bound" = yes ] && agents+=(depth_cuprl_groundtruth)
baselines=(random circle stationary)

if [ -n "${DCUPRL_BIN_DIR:-}" ]; then
  bin=$DCUPRL_BIN_DIR
else
  tools/setup.sh
  bin=$(tools/build.sh)
fi
mkdir -p "$out"
started=$(date -u +%Y-%m-%dT%H:%M:%SZ)
timings=$out/timings.csv
echo "stage,seconds" > "$timings.partial"
stage_start=$SECONDS
stage_done() {  # stage_done NAME: the wall time since the previous stage ended
  echo "$1,$((SECONDS - stage_start))" >> "$timings.partial"
  stage_start=$SECONDS
}

case "$profile" in
  smoke) pre_worlds=procedural:100:2; pre_n=2; pre_len=12; held_n=1; held_len=12 ;;
  quick|compare) pre_worlds=procedural:100:16; pre_n=32; pre_len=100; held_n=8; held_len=100 ;;
  *)     pre_worlds=procedural:100:200; pre_n=400; pre_len=500; held_n=50; held_len=500 ;;
esac
common=(--config "$config" --registry "$registry")

echo "== collect: stage1 random-flight sequences ($profile profile) =="
"$bin/collect" "${common[@]}" --world stage1 --seed "$seed" --out "$out/sequences.h5" --resume
"$bin/dataset_inspect" "$out/sequences.h5" --full
"$bin/dataset_inspect" "$out/sequences.h5" --motion --stride 4  # learnable by self-supervised depth? (README)
echo "== collect: pretraining set over $pre_worlds, held-out stage1 set =="
"$bin/collect" "${common[@]}" --world "$pre_worlds" --seed "$seed" --sequences "$pre_n" --length "$pre_len" \
  --out "$out/pretrain_sequences.h5" --resume
"$bin/collect" "${common[@]}" --world stage1 --seed $((seed + 1000)) --sequences "$held_n" --length "$held_len" \
  --out "$out/heldout_sequences.h5" --resume
stage_done collect

echo "== depth_train: pretrain on procedural worlds, finetune on stage1 =="
mkdir -p "$out/depth"
"$bin/depth_train" pretrain "${common[@]}" --data "$out/pretrain_sequences.h5" --seed "$seed" \
  --out "$out/depth/pretrain.pt" --resume
stage_done depth_pretrain
"$bin/depth_train" finetune "${common[@]}" --data "$out/sequences.h5" --init "$out/depth/pretrain.pt" --seed "$seed" \
  --out "$out/depth/finetune.pt" --resume
stage_done depth_finetune
echo "== depth_train eval: held-out stage1 sequences =="
"$bin/depth_train" eval "${common[@]}" --model "$out/depth/finetune.pt" --data "$out/heldout_sequences.h5" \
  --samples "$out/depth/samples.png" | tee "$out/depth/eval.txt"
stage_done depth_eval

for world in "${worlds[@]}"; do
  for s in "${seeds[@]}"; do
    for agent in "${agents[@]}"; do
      name=$(agent_name "$agent" "$s")
      method=${agent%_groundtruth}
      source=model; [ "$agent" != "$method" ] && source=groundtruth
      echo "== rl_train: $method on $world, seed $s, depth source $source (curl_rgb sees RGB) =="
      mkdir -p "$out/rl/$world"
      "$bin/rl_train" "${common[@]}" --method "$method" --world "$world" --depth-model "$out/depth/finetune.pt" \
        --depth-source "$source" --seed "$s" --out "$out/rl/$world/$name" --resume | tee "$out/rl/$world/$name.txt"
      stage_done "rl_train $name $world"
    done
  done
done

for world in "${worlds[@]}"; do
  for s in "${seeds[@]}"; do
    for agent in "${agents[@]}"; do
      name=$(agent_name "$agent" "$s")
      echo "== evaluate: $name on $world =="
      "$bin/evaluate" run "${common[@]}" --agent "$out/rl/$world/$name" --world "$world" --seed "$eval_seed" \
        --out "$out/eval/$world/$name" --resume
      stage_done "evaluate $name $world"
    done
  done
  for policy in "${baselines[@]}"; do
    echo "== evaluate: baseline $policy on $world =="
    "$bin/evaluate" run "${common[@]}" --policy "$policy" --world "$world" --seed "$eval_seed" \
      --out "$out/eval/$world/$policy" --resume
  done
  stage_done "evaluate baselines $world"
done

# One registry row for the pipeline run itself, then the report (which lists it).
sqlite3 "$registry" "INSERT INTO runs(stage, name, config_json, git_rev, host, started_at, finished_at, status)
  VALUES('pipeline', '$out', '{\"profile\":\"$profile\",\"run\":{\"seeds\":\"${seeds[*]}\",\"eval_seed\":$eval_seed}}',
  '$(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)', '$(hostname)', '$started', '$(date -u +%Y-%m-%dT%H:%M:%SZ)', 'finished');"
echo "== evaluate report =="
"$bin/evaluate" report "${common[@]}" --runs "$out" --out "$out/report"
stage_done report
mv "$timings.partial" "$timings"

echo
echo "pipeline ($profile) produced:"
echo "  $out/report/index.html   the report: tables, learning curves, trajectory maps, depth quality, every run"
echo "  $out/report/summary.md   the same tables in Markdown"
echo "  $out/depth/finetune.pt   the depth model (metric scale inside); $out/depth/eval.txt its metrics"
echo "  $out/rl/<world>/<method>/   agents: checkpoint/ (last), best/, eval.csv (learning curve), episodes.csv"
echo "  $out/eval/<world>/<policy>/ episodes.h5 (every episode), summary.json"
echo "  $timings   wall seconds per stage; $registry (sqlite3 $registry 'select id, stage, name, status from runs')"
echo "Wall time per stage (s):"
column -t -s, "$timings" 2>/dev/null || cat "$timings"
echo "Open the report: xdg-open $out/report/index.html"
