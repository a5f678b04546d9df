#!/usr/bin/env bash
# The main job: the whole pipeline on the shipped default world. Idempotent and resumable: rerunning it
# after an interrupt continues where it stopped; rerunning it after it finished only checks the outputs.
#   tools/pipeline.sh [quick|paper|smoke]   (default quick; outputs in runs/<profile>/)
# Stages so far: collect (stage1 random-flight sequences, procedural pretraining worlds, a held-out stage1
# set), depth_train pretrain -> finetune -> eval, rl_train depth_cuprl. Later stages extend this script.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
profile=${1:-quick}
config=assets/configs/$profile.yaml
[ -f "$config" ] || { echo "pipeline.sh: no profile '$profile' ($config missing)" >&2; exit 2; }
out=runs/$profile
registry=runs/registry.sqlite
seed=${DCUPRL_SEED:-1}

tools/setup.sh
bin=$(tools/build.sh)
mkdir -p "$out"
started=$(date -u +%Y-%m-%dT%H:%M:%SZ)

case "$profile" in
  smoke) pre_worlds=procedural:100:2; pre_n=2; pre_len=12; held_n=1; held_len=12 ;;
  quick) pre_worlds=procedural:100:16; pre_n=32; pre_len=100; held_n=8; held_len=100 ;;
  *)     pre_worlds=procedural:100:200; pre_n=400; pre_len=500; held_n=50; held_len=500 ;;
esac
common=(--config "$config" --registry "$registry")

echo "== collect: stage1 random-flight sequences ($profile profile) =="
"$bin/collect" "${common[@]}" --world stage1 --seed "$seed" --out "$out/sequences.h5" --resume
"$bin/dataset_inspect" "$out/sequences.h5" --full
echo "== collect: pretraining set over $pre_worlds, held-out stage1 set =="
"$bin/collect" "${common[@]}" --world "$pre_worlds" --seed "$seed" --sequences "$pre_n" --length "$pre_len" \
  --out "$out/pretrain_sequences.h5" --resume
"$bin/collect" "${common[@]}" --world stage1 --seed $((seed + 1000)) --sequences "$held_n" --length "$held_len" \
  --out "$out/heldout_sequences.h5" --resume

echo "== depth_train: pretrain on procedural worlds, finetune on stage1 =="
mkdir -p "$out/depth"
"$bin/depth_train" pretrain "${common[@]}" --data "$out/pretrain_sequences.h5" --seed "$seed" \
  --out "$out/depth/pretrain.pt" --resume
"$bin/depth_train" finetune "${common[@]}" --data "$out/sequences.h5" --init "$out/depth/pretrain.pt" --seed "$seed" \
  --out "$out/depth/finetune.pt" --resume
echo "== depth_train eval: held-out stage1 sequences =="
"$bin/depth_train" eval "${common[@]}" --model "$out/depth/finetune.pt" --data "$out/heldout_sequences.h5" \
  --samples "$out/depth/samples.png" | tee "$out/depth/eval.txt"

echo "== rl_train: depth_cuprl on stage1, on the finetuned model's depth =="
mkdir -p "$out/rl"
"$bin/rl_train" "${common[@]}" --method depth_cuprl --world stage1 --depth-model "$out/depth/finetune.pt" --seed "$seed" \
  --out "$out/rl/depth_cuprl" --resume | tee "$out/rl/depth_cuprl.txt"

# One registry row for the pipeline run itself.
sqlite3 "$registry" "INSERT INTO runs(stage, name, config_json, git_rev, host, started_at, finished_at, status)
  VALUES('pipeline', '$out', '{\"profile\":\"$profile\",\"seed\":$seed}', '$(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)',
  '$(hostname)', '$started', '$(date -u +%Y-%m-%dT%H:%M:%SZ)', 'finished');"

echo
echo "pipeline ($profile) produced:"
echo "  $out/sequences.h5   $(du -h "$out/sequences.h5" | cut -f1)   (h5ls -r $out/sequences.h5; $bin/dataset_inspect $out/sequences.h5)"
echo "  $out/depth/finetune.pt        the depth model (metric scale inside); metrics in $out/depth/*.metrics.csv"
echo "  $out/depth/eval.txt           the depth table above; $out/depth/samples.png: RGB | ground truth | prediction"
echo "  $out/rl/depth_cuprl/         the agent: checkpoint/ (last), best/, eval.csv (learning curve), episodes.csv"
echo "  $registry    (sqlite3 $registry 'select id, stage, name, status from runs')"
echo "Look at frames: $bin/dataset_export $out/sequences.h5 --out $out/frames --max-sequences 2"
