#!/bin/bash
# The first GPU numbers in one command, on a machine with a (CUDA) PyTorch, CMake and a compiler but none of
# Debian's libraries, after tools/gpu/prepare.sh filled device/ here: builds the LibTorch parts against
# that PyTorch's LibTorch (tools/gpu/CMakeLists.txt), runs bench_roofline on the device (depth inference,
# the depth training step and the agent update, with the device's own matrix-product and convolution
# rates), then the references' same calls on the same device (reference_bench.py: CURL's update,
# SC-SfMLearner's step and inference), each in fp32 and bf16, and writes OUT/table.md side by side (with
# revision, device, date and command), OUT/roofline/, OUT/reference.jsonl and the logs. Sized for the
# device machine's 10 minutes a command (not yet run on a GPU); --device cpu checks the same script here.
#
#   tools/gpu/run.sh [--device cuda|cpu] [--seconds S] [--out DIR] [--torch-dir DIR]
#
# OUT defaults to $OUT (the device machine's result folder) or device-results/. --torch-dir: a LibTorch's
# share/cmake/Torch (default: the python3 torch's own, else Debian's).
set -euo pipefail
cd "$(dirname "$0")/../.."
usage() { sed -n '2,14p' "$0" | sed 's/^# \{0,1\}//' >&"${2:-1}"; exit "$1"; }
DEVICE=cuda SECONDS_EACH=2 RESULTS=${OUT:-device-results} TORCH_DIR=""
while [ $# -gt 0 ]; do
  case "$1" in
    --device) DEVICE="$2"; shift 2 ;;
    --seconds) SECONDS_EACH="$2"; shift 2 ;;
    --out) RESULTS="$2"; shift 2 ;;
    --torch-dir) TORCH_DIR="$2"; shift 2 ;;
    -h|--help) usage 0 ;;
    *) echo "run.sh: unknown argument '$1'" >&2; usage 2 2 ;;
  esac
done
[[ "$DEVICE" =~ ^(cuda|cpu)$ ]] || { echo "run.sh: --device '$DEVICE': cuda or cpu" >&2; exit 2; }
[ -f device/revision ] || { echo "run.sh: device/ missing: run tools/gpu/prepare.sh before carrying the tree" >&2; exit 2; }
PY=""
for candidate in python3 /usr/bin/python3; do  # the first that has torch
  if "$candidate" -c "import torch" 2>/dev/null; then PY=$(command -v "$candidate"); break; fi
done
[ -n "$PY" ] || { echo "run.sh: no python3 here imports torch" >&2; exit 1; }
if [ -z "$TORCH_DIR" ]; then
  TORCH_DIR=$($PY -c "import os, torch; print(os.path.join(torch.utils.cmake_prefix_path, 'Torch'))")
  [ -f "$TORCH_DIR/TorchConfig.cmake" ] || TORCH_DIR=/usr/lib/x86_64-linux-gnu/cmake/Torch
fi
[ -f "$TORCH_DIR/TorchConfig.cmake" ] || { echo "run.sh: no TorchConfig.cmake in '$TORCH_DIR' (--torch-dir)" >&2; exit 1; }
mkdir -p "$RESULTS"
RESULTS=$(cd "$RESULTS" && pwd)
start=$(date +%s)
elapsed() { echo "$(( $(date +%s) - start )) s"; }

echo "run.sh: building against $TORCH_DIR" >&2
build=build-device
cmake -S tools/gpu -B "$build" -DCMAKE_BUILD_TYPE=Release -DTorch_DIR="$TORCH_DIR" \
  -DDCUPRL_HEADERS="$PWD/device/headers" -DDCUPRL_REVISION="$(cat device/revision)" > "$RESULTS/build.log" 2>&1 &&
  cmake --build "$build" --parallel "$(nproc)" >> "$RESULTS/build.log" 2>&1 ||
  { tail -n 40 "$RESULTS/build.log" >&2; echo "run.sh: the build failed ($(elapsed)); $RESULTS/build.log" >&2; exit 1; }
echo "run.sh: built ($(elapsed))" >&2

machine=()  # the table names the GPU; on the CPU bench_roofline names the CPU itself
[ "$DEVICE" = cuda ] && machine=(--machine "$($PY -c "import torch; print(torch.cuda.get_device_name())")")
THREADS=$(nproc)
# tcmalloc where this machine has it (Debian's): LibTorch's CPU paths are several times slower without it.
TCMALLOC=/usr/lib/x86_64-linux-gnu/libtcmalloc_minimal.so.4
PRELOAD=""; [ -f "$TCMALLOC" ] && PRELOAD=$TCMALLOC
LD_PRELOAD=$PRELOAD "$build/bench_roofline" --device "$DEVICE" --seconds "$SECONDS_EACH" "${machine[@]}" --out "$RESULTS/roofline" \
  > "$RESULTS/roofline.txt" 2> "$RESULTS/roofline.log" ||
  { tail -n 20 "$RESULTS/roofline.log" >&2; echo "run.sh: bench_roofline failed ($(elapsed))" >&2; exit 1; }
echo "run.sh: bench_roofline done ($(elapsed))" >&2

: > "$RESULTS/reference.jsonl"
reference() {  # work [args]: one JSON line, or the error in reference.log
  LD_PRELOAD=$PRELOAD $PY -W ignore tools/bench/reference_bench.py "$@" --curl device/curl --scsfm device/scsfm --threads "$THREADS" \
    --device "$DEVICE" --min-seconds "$SECONDS_EACH" >> "$RESULTS/reference.jsonl" 2>> "$RESULTS/reference.log" ||
    echo "run.sh: reference_bench.py $* failed (reference.log)" >&2
}
for p in fp32 bf16; do
  reference curl-update --precision "$p"
  reference scsfm-step --precision "$p"
  reference scsfm-inference --batch 1 --precision "$p"
  reference scsfm-inference --batch 32 --precision "$p"
done
echo "run.sh: references done ($(elapsed))" >&2

$PY - "$RESULTS" "$(elapsed)" "tools/gpu/run.sh --device $DEVICE --seconds $SECONDS_EACH" <<'PY'
import json, os, sys
out, took, command = sys.argv[1:4]
roof = json.load(open(os.path.join(out, "roofline", "results.json")))
written = roof["written"]
refs = [json.loads(l) for l in open(os.path.join(out, "reference.jsonl")) if l.strip()]
def ours(path, size, precision):
    for p in roof["paths"]:
        if p["path"].startswith(path) and p["size"] == size and p["precision"] == precision:
            return p["ms"]
def theirs(prefix, precision):
    for r in refs:
        if r["work"].startswith(prefix) and r["precision"] == precision:
            return r.get("rate"), r.get("error")
    return None, "not run (reference.log)"
rows = [  # (work, our path, our size, per-call units, reference work prefix, unit)
    ("agent update, batch 128, 3 x 84 x 84", "agent update", "100 / 84 px, hidden 1024 (paper)", 1, "CURL CurlSacAgent.update", "updates/s"),
    ("depth training step, batch 4, 160 x 128", "depth training step", "160 x 128", 1, "SC-SfMLearner train step", "steps/s"),
    ("depth inference, batch 1, 160 x 128", "depth inference, batch 1", "160 x 128", 1, "SC-SfMLearner DispResNet inference, batch 1,", "frames/s"),
    ("depth inference, batch 32, 160 x 128", "depth inference, batch 32", "160 x 128", 32, "SC-SfMLearner DispResNet inference, batch 32,", "frames/s"),
]
lines = ["# The project beside the reference implementations on " + written["machine"].split(",")[0], "",
         f"Written {written['time']} by `{command}` at revision {written['revision']}; {written['machine']}; "
         f"the whole command took {took}.", "",
         "| work | unit | reference fp32 | project fp32 | fp32 / fp32 | reference bf16 | project bf16 | bf16 / bf16 |",
         "|---|---|---:|---:|---:|---:|---:|---:|"]
for work, path, size, per_call, prefix, unit in rows:
    cells = [work, unit]
    for precision in ("fp32", "bf16"):
        ms = ours(path, size, precision)
        mine = per_call * 1000.0 / ms if ms else None
        rate, error = theirs(prefix, precision)
        cells += [f"{rate:.1f}" if rate else f"fails: {error}", f"{mine:.1f}" if mine else "not run",
                  f"{mine / rate:.2f}x" if mine and rate else "-"]
    lines.append("| " + " | ".join(cells) + " |")
lines += ["", "The project's update is Agent::update on a batch already sampled (bench_roofline); CURL's includes its",
          "sampler's crops. The project's inference is DepthModel::predict from uint8 frames in host memory to depth",
          "in host memory; the reference's is DispResNet's forward on a tensor already on the device.", "",
          "The device's own rates and each path's share of them: roofline/table.md."]
open(os.path.join(out, "table.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
echo "run.sh: wrote $RESULTS/table.md ($(elapsed))" >&2
