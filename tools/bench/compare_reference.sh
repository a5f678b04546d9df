#!/bin/bash
# The project's hot paths side by side with the reference implementations' own code, on this machine, in
# one run: CURL's CurlSacAgent.update against bench_agent's BM_AgentUpdate (batch 128, 3 x 84 x 84 from
# 100 x 100; PER on our side), SC-SfMLearner's training step against bench_depth's BM_TrainStep (batch 4,
# 160 x 128) and its DispResNet inference against BM_Inference (batch 1 and 32). Same threads, tcmalloc on
# both sides, the same LibTorch (Debian's python3-torch is the libtorch the project links), alternating
# reference and project for --rounds rounds; prints each median and the ratio project / reference, for
# the project in fp32 and (where the CPU has native bf16) bf16. The references run from checkouts you
# provide (nothing of theirs is in this repository; tools/bench/reference_bench.py only times their calls).
#
#   tools/bench/compare_reference.sh --curl DIR --scsfm DIR [--threads N] [--rounds R] [--out FILE.json]
#
# CURL: https://github.com/MishaLaskin/curl   SC-SfMLearner: https://github.com/JiawangBian/SC-SfMLearner-Release
set -euo pipefail
cd "$(dirname "$0")/../.."

usage() {  # the header above: to stdout for --help, to stderr after a bad argument
  local fd=1; [ "${1:-0}" -eq 0 ] || fd=2
  sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//' >&"$fd"
  exit "${1:-0}"
}
CURL="" SCSFM="" THREADS=2 ROUNDS=2 OUT=""
while [ $# -gt 0 ]; do
  case "$1" in
    --curl) CURL="$2"; shift 2 ;;
    --scsfm) SCSFM="$2"; shift 2 ;;
    --threads) THREADS="$2"; shift 2 ;;
    --rounds) ROUNDS="$2"; shift 2 ;;
    --out) OUT="$2"; shift 2 ;;
    -h|--help) usage 0 ;;
    *) echo "compare_reference.sh: unknown argument '$1'" >&2; usage 2 ;;
  esac
done
[ -n "$CURL" ] && [ -n "$SCSFM" ] || { echo "compare_reference.sh: --curl DIR and --scsfm DIR are required" >&2; exit 2; }
[ -f "$CURL/curl_sac.py" ] || { echo "compare_reference.sh: --curl $CURL: no curl_sac.py there (a CURL checkout?)" >&2; exit 2; }
[ -f "$SCSFM/models/DispResNet.py" ] && [ -f "$SCSFM/loss_functions.py" ] ||
  { echo "compare_reference.sh: --scsfm $SCSFM: no models/DispResNet.py and loss_functions.py there (an SC-SfMLearner checkout?)" >&2; exit 2; }
[[ "$THREADS" =~ ^[1-9][0-9]*$ ]] || { echo "compare_reference.sh: --threads $THREADS: a positive integer" >&2; exit 2; }
[[ "$ROUNDS" =~ ^[1-9][0-9]*$ ]] || { echo "compare_reference.sh: --rounds $ROUNDS: a positive integer" >&2; exit 2; }

# The references' Python side: Debian's torch and torchvision (the same libtorch 1.13 as the project).
PY=/usr/bin/python3
if ! $PY -c "import torch, torchvision, numpy" 2>/dev/null; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO=sudo
  echo "compare_reference.sh: installing python3-torch python3-torchvision python3-numpy (Debian)" >&2
  $SUDO apt-get install -y --no-install-recommends python3-torch python3-torchvision python3-numpy >&2
fi
[ -x build/bin/bench_agent ] && [ -x build/bin/bench_depth ] || tools/build.sh >&2
TCMALLOC=/usr/lib/x86_64-linux-gnu/libtcmalloc_minimal.so.4
[ -f "$TCMALLOC" ] || { echo "compare_reference.sh: $TCMALLOC missing (tools/setup.sh installs it)" >&2; exit 1; }

WORK=$(mktemp -d); trap 'rm -rf "$WORK"' EXIT
reference() {  # work [args]: one JSON line appended to $WORK/reference.jsonl
  LD_PRELOAD=$TCMALLOC OMP_NUM_THREADS=$THREADS $PY -W ignore tools/bench/reference_bench.py "$@" \
    --curl "$CURL" --scsfm "$SCSFM" --threads "$THREADS" >> "$WORK/reference.jsonl"
}
project() {  # binary filter: Google Benchmark's JSON, one file per call
  local n; n=$(ls "$WORK" | grep -c '^project_' || true)
  DCUPRL_THREADS=$THREADS "build/bin/$1" --benchmark_filter="$2" --benchmark_format=json \
    > "$WORK/project_$n.json" 2> "$WORK/project_$n.log"
}
echo "compare_reference.sh: $ROUNDS rounds, $THREADS threads, $(nproc) cores; $(lscpu | sed -n 's/^Model name: *//p')" >&2
for r in $(seq 1 "$ROUNDS"); do
  echo "round $r/$ROUNDS: agent update" >&2
  reference curl-update
  project bench_agent 'BM_AgentUpdate/curl:1/'
  echo "round $r/$ROUNDS: depth training step" >&2
  reference scsfm-step
  project bench_depth 'BM_TrainStep/'
  echo "round $r/$ROUNDS: depth inference" >&2
  reference scsfm-inference --batch 1 --min-seconds 5
  reference scsfm-inference --batch 32 --min-seconds 5
  project bench_depth 'BM_Inference/'
done

$PY - "$WORK" "$OUT" <<'EOF'
import glob, json, statistics, sys
work, out = sys.argv[1], sys.argv[2]
ref = {}
for line in open(f"{work}/reference.jsonl"):
    j = json.loads(line)
    ref.setdefault(j["work"], []).append(j["rate"])
ours = {}
for path in sorted(glob.glob(f"{work}/project_*.json")):
    for b in json.load(open(path))["benchmarks"]:
        if b.get("error_occurred"):
            continue
        counter = next(k for k in ("updates/s", "snippets/s", "frames/s") if k in b)
        rate = b[counter] / 4 if counter == "snippets/s" else b[counter]  # snippets/s at batch 4 -> it/s
        ours.setdefault(b["run_name"], []).append(rate)
rows = [
    ("CURL-SAC update, batch 128, 3 x 84 x 84 (PER on our side)", "CURL CurlSacAgent.update, batch 128, 3 x 84 x 84",
     "BM_AgentUpdate/curl:1/bf16:{}/min_time:10.000/real_time", "updates/s"),
    ("depth training step, batch 4, 160 x 128", "SC-SfMLearner train step, batch 4, 160 x 128",
     "BM_TrainStep/batch:4/bf16:{}/joint:0/min_time:10.000/real_time", "it/s"),
    ("depth training step, joint passes (depth.joint_passes)", "SC-SfMLearner train step, batch 4, 160 x 128",
     "BM_TrainStep/batch:4/bf16:{}/joint:1/min_time:10.000/real_time", "it/s"),
    ("DispResNet inference, batch 1, 160 x 128", "SC-SfMLearner DispResNet inference, batch 1, 160 x 128",
     "BM_Inference/batch:1/bf16:{}/min_time:5.000/real_time", "frames/s"),
    ("DispResNet inference, batch 32, 160 x 128", "SC-SfMLearner DispResNet inference, batch 32, 160 x 128",
     "BM_Inference/batch:32/bf16:{}/min_time:5.000/real_time", "frames/s"),
]
med = lambda v: statistics.median(v) if v else float("nan")
fmt = lambda x: "n/a" if x != x else f"{x:.3g}"
print("| work | reference | project fp32 | ratio | project bf16 | ratio |")
print("|---|---|---|---|---|---|")
table = []
for label, ref_key, our_key, unit in rows:
    r = med(ref.get(ref_key, []))
    f32, b16 = med(ours.get(our_key.format(0), [])), med(ours.get(our_key.format(1), []))
    table.append({"work": label, "unit": unit, "reference": r, "fp32": f32, "bf16": b16,
                  "reference_runs": ref.get(ref_key, []), "fp32_runs": ours.get(our_key.format(0), []),
                  "bf16_runs": ours.get(our_key.format(1), [])})
    print(f"| {label} | {fmt(r)} {unit} | {fmt(f32)} | {fmt(f32 / r)}x | {fmt(b16)} | {fmt(b16 / r)}x |")
if out:
    json.dump(table, open(out, "w"), indent=1)
EOF
