#!/usr/bin/env bash
# The depth network's held-out AbsRel against iterations, from the model snapshots of one or more runs
# (depth.snapshot_every): every snapshot evaluated once with depth_train eval (kept beside the figure, so a
# rerun evaluates only new snapshots), then evaluate depth-curve draws and tabulates them.
#   tools/depth_curve.sh --data HELDOUT.h5 --out DIR [--bin build/bin] [--config PROFILE] [--registry R] [--title T] \
#       --series "LABEL=RUN.pt.snapshots[,NEXT_STAGE.pt.snapshots]" ...
# A series of two stages (pretrain, then finetune) counts the second's iterations after the first's last.
set -euo pipefail
BIN=build/bin CONFIG=assets/configs/quick.yaml REGISTRY=runs/registry.sqlite DATA= OUT= TITLE="Held-out AbsRel against depth iterations"
SERIES=()
usage() { sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit "${1:-0}"; }
while [ $# -gt 0 ]; do
  case "$1" in
    --data) DATA=$2; shift 2 ;;
    --out) OUT=$2; shift 2 ;;
    --bin) BIN=$2; shift 2 ;;
    --config) CONFIG=$2; shift 2 ;;
    --title) TITLE=$2; shift 2 ;;
    --registry) REGISTRY=$2; shift 2 ;;
    --series) SERIES+=("$2"); shift 2 ;;
    -h|--help) usage ;;
    *) echo "depth_curve.sh: unknown argument '$1'" >&2; usage 2 >&2 ;;
  esac
done
[ -n "$DATA" ] && [ -n "$OUT" ] && [ ${#SERIES[@]} -gt 0 ] || { echo "depth_curve.sh: --data, --out and --series are required" >&2; exit 2; }
[ -f "$DATA" ] || { echo "depth_curve.sh: --data $DATA: no such file" >&2; exit 2; }
ARGS=()
for spec in "${SERIES[@]}"; do
  label=${spec%%=*} dirs=${spec#*=}
  [ "$label" != "$spec" ] && [ -n "$label" ] || { echo "depth_curve.sh: --series '$spec': expected LABEL=FOLDER[,FOLDER]" >&2; exit 2; }
  slug=$(printf '%s' "$label" | tr -c 'A-Za-z0-9' '_')
  evals="$OUT/evals/$slug"
  mkdir -p "$evals"
  offset=0
  IFS=',' read -ra stages <<< "$dirs"
  for dir in "${stages[@]}"; do
    snaps=("$dir"/it_*.pt)
    [ -e "${snaps[0]}" ] || { echo "depth_curve.sh: $dir: no it_*.pt snapshots (depth.snapshot_every)" >&2; exit 2; }
    last=0
    for snap in "${snaps[@]}"; do
      n=$(basename "$snap" .pt); n=$((10#${n#it_}))
      total=$((offset + n)); last=$n
      table=$(printf '%s/it_%06d.txt' "$evals" "$total")
      [ -f "$table" ] && continue
      "$BIN/depth_train" eval --config "$CONFIG" --registry "$REGISTRY" --model "$snap" --data "$DATA" \
        > "$table.partial"
      mv "$table.partial" "$table"
      echo "$label: $snap -> $table"
    done
    offset=$((offset + last))
  done
  ARGS+=(--series "$label=$evals")
done
"$BIN/evaluate" depth-curve "${ARGS[@]}" --out "$OUT" --title "$TITLE"
