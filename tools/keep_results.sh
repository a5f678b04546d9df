#!/usr/bin/env bash
# Keeps a run's result parts with the repository and writes their report from them alone:
#   tools/keep_results.sh RUNS/<profile> NAME [BIN_DIR]
# copies RUNS/<profile>/parts/part*/ (each a dcuprl.results_part folder: manifest.json with revision, machine
# and dates, every evaluation's summary.json, every agent's eval.csv and episodes.csv) to docs/results/NAME/,
# replacing a part kept before only by the same part of a newer run, then runs `evaluate aggregate` over every
# part kept there into docs/results/NAME/report/ (summary.md, index.html, results.json, figures), which names
# the parts still missing.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [ $# -lt 2 ]; then sed -n '2,8p' "$0" >&2; exit 2; fi
src=$1 name=$2 bin=${3:-$root/build/bin}
[ -d "$src/parts" ] || { echo "keep_results.sh: $src/parts: no result parts there (run DCUPRL_PART=N tools/pipeline.sh)" >&2; exit 2; }
dest=$root/docs/results/$name
mkdir -p "$dest"
for part in "$src"/parts/part*/; do
  part=${part%/}
  [ -f "$part/manifest.json" ] || continue
  rm -rf "$dest/$(basename "$part").partial"
  cp -r "$part" "$dest/$(basename "$part").partial"
  rm -rf "${dest:?}/$(basename "$part")"
  mv "$dest/$(basename "$part").partial" "$dest/$(basename "$part")"
  echo "kept $part -> docs/results/$name/$(basename "$part")"
done
"$bin/evaluate" aggregate "$dest"/part*/ --out "$dest/report"
# The README's and the docs pages' copies of the report's tables, where they have a block for this name.
python3 "$root/tools/results_block.py" refresh "$name"
