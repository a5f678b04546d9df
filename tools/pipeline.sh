#!/usr/bin/env bash
# The main job: the whole pipeline on the shipped default world. Idempotent and resumable: rerunning it
# after an interrupt continues where it stopped; rerunning it after it finished only checks the outputs.
#   tools/pipeline.sh [quick|paper|smoke]   (default quick; outputs in runs/<profile>/)
# Stages so far: collect (stage1 random-flight sequences). Later stages extend this script.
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

echo "== collect: stage1 random-flight sequences ($profile profile) =="
"$bin/collect" --config "$config" --world stage1 --seed "$seed" --out "$out/sequences.h5" \
  --registry "$registry" --resume
"$bin/dataset_inspect" "$out/sequences.h5" --full

# One registry row for the pipeline run itself.
sqlite3 "$registry" "INSERT INTO runs(stage, name, config_json, git_rev, host, started_at, finished_at, status)
  VALUES('pipeline', '$out', '{\"profile\":\"$profile\",\"seed\":$seed}', '$(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)',
  '$(hostname)', '$started', '$(date -u +%Y-%m-%dT%H:%M:%SZ)', 'finished');"

echo
echo "pipeline ($profile) produced:"
echo "  $out/sequences.h5   $(du -h "$out/sequences.h5" | cut -f1)   (h5ls -r $out/sequences.h5; $bin/dataset_inspect $out/sequences.h5)"
echo "  $registry    (sqlite3 $registry 'select id, stage, name, status from runs')"
echo "Look at frames: $bin/dataset_export $out/sequences.h5 --out $out/frames --max-sequences 2"
