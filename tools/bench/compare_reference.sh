#!/bin/bash
# The project's hot paths side by side with the reference implementations' own code, on this machine, in
# one run: CURL's CurlSacAgent.update against bench_agent's BM_AgentUpdate (batch 128, 3 x 84 x 84 from
# 100 x 100; PER on our side), SC-SfMLearner's training step against bench_depth's BM_TrainStep (batch 4,
# 160 x 128) and its DispResNet inference against BM_Inference (batch 1 and 32). Same threads, tcmalloc on
# both sides, the same LibTorch (Debian's python3-torch is the libtorch the project links), alternating
# reference and project for --rounds rounds; like against like: both sides in fp32 and, where the CPU has
# native bf16, both in bf16 (the references under torch.autocast("cpu", bfloat16); where their code fails
# that way the table says so, with the error). Prints the medians and the ratios project / reference; with
# --out DIR also writes DIR/table.md (the table, with the revision, machine, date and command) and
# DIR/results.json (every round). The references run from checkouts you provide (nothing of theirs is in this
# repository; tools/bench/reference_bench.py only times their calls).
#
#   tools/bench/compare_reference.sh --curl DIR --scsfm DIR [--threads N] [--rounds R] [--out DIR]
#
# CURL: https://github.com/MishaLaskin/curl   SC-SfMLearner: https://github.com/JiawangBian/SC-SfMLearner-Release
set -euo pipefail
cd "$(dirname "$0")/../.."

usage() {  # the header above: to stdout for --help, to stderr after a bad argument
  local fd=1; [ "${1:-0}" -eq 0 ] || fd=2
  sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//' >&"$fd"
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
CPU=$(lscpu | sed -n 's/^Model name: *//p')
precisions="fp32"
grep -qw avx512_bf16 /proc/cpuinfo || grep -qw amx_bf16 /proc/cpuinfo && precisions="fp32 bf16"
echo "compare_reference.sh: $ROUNDS rounds, $THREADS threads, $(nproc) cores; $CPU; precisions: $precisions" >&2
for r in $(seq 1 "$ROUNDS"); do
  echo "round $r/$ROUNDS: agent update" >&2
  for p in $precisions; do reference curl-update --precision "$p"; done
  project bench_agent 'BM_AgentUpdate/curl:1/'
  echo "round $r/$ROUNDS: depth training step" >&2
  for p in $precisions; do reference scsfm-step --precision "$p"; done
  project bench_depth 'BM_TrainStep/'
  echo "round $r/$ROUNDS: depth inference" >&2
  for p in $precisions; do
    reference scsfm-inference --batch 1 --min-seconds 5 --precision "$p"
    reference scsfm-inference --batch 32 --min-seconds 5 --precision "$p"
  done
  project bench_depth 'BM_Inference(Frozen)?/'
done

revision=$(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
[ -z "$(git status --porcelain --untracked-files=no 2>/dev/null)" ] || revision="$revision-dirty"
checkout() { git -C "$1" rev-parse --short=12 HEAD 2>/dev/null || echo "a checkout without git metadata"; }
header="Written $(date -u +%Y-%m-%dT%H:%M:%SZ) by \`tools/bench/compare_reference.sh --rounds $ROUNDS --threads $THREADS\` at revision $revision; $CPU, $(nproc) cores; libtorch $($PY -c 'import torch; print(torch.__version__)'); CURL $(checkout "$CURL"), SC-SfMLearner $(checkout "$SCSFM")."

THREADS=$THREADS $PY - "$WORK" "$OUT" "$header" <<'EOF'
import glob, json, os, statistics, sys
work, out, header = sys.argv[1], sys.argv[2], sys.argv[3]
ref, ref_errors = {}, {}
for line in open(f"{work}/reference.jsonl"):
    j = json.loads(line)
    key = (j["work"], j["precision"])
    if j["rate"] is None:
        ref_errors[key] = j["error"]
    else:
        ref.setdefault(key, []).append(j["rate"])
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
    ("DispResNet inference, batch 1, frozen graph (depth.inference_graph, fp32 only)",
     "SC-SfMLearner DispResNet inference, batch 1, 160 x 128", "BM_InferenceFrozen/batch:1/min_time:5.000/real_time", "frames/s"),
    ("DispResNet inference, batch 32, frozen graph (depth.inference_graph, fp32 only)",
     "SC-SfMLearner DispResNet inference, batch 32, 160 x 128", "BM_InferenceFrozen/batch:32/min_time:5.000/real_time", "frames/s"),
]
med = lambda v: statistics.median(v) if v else float("nan")
fmt = lambda x: "n/a" if x != x else f"{x:.3g}"
ratio = lambda a, b: "n/a" if a != a or b != b else f"{a / b:.2f}x"
lines = [f"| work ({os.environ['THREADS']} threads) | reference fp32 | project fp32 | fp32 / fp32 | reference bf16 | project bf16 | bf16 / bf16 |",
         "|---|---|---|---|---|---|---|"]
table, notes = [], []
for label, ref_key, our_key, unit in rows:
    r32, r16 = med(ref.get((ref_key, "fp32"), [])), med(ref.get((ref_key, "bf16"), []))
    f32 = med(ours.get(our_key.format(0), []))
    b16 = med(ours.get(our_key.format(1), [])) if "{}" in our_key else float("nan")  # fp32-only work: no bf16
    error = ref_errors.get((ref_key, "bf16"))
    table.append({"work": label, "unit": unit, "reference_fp32": r32, "reference_bf16": r16, "fp32": f32, "bf16": b16,
                  "reference_bf16_error": error, "reference_fp32_runs": ref.get((ref_key, "fp32"), []),
                  "reference_bf16_runs": ref.get((ref_key, "bf16"), []), "fp32_runs": ours.get(our_key.format(0), []),
                  "bf16_runs": ours.get(our_key.format(1), [])})
    if error:
        ref16, ratio16 = "does not run ¹", f"({ratio(b16, r32)} against its fp32)"
        if not notes:
            notes.append(f"¹ The reference's code fails under torch.autocast(\"cpu\", dtype=torch.bfloat16): \"{error}\"; "
                         "the project's bf16 is set against the reference's fp32 instead.")
    else:
        ref16, ratio16 = f"{fmt(r16)} {unit}", ratio(b16, r16)
    lines.append(f"| {label} | {fmt(r32)} {unit} | {fmt(f32)} | {ratio(f32, r32)} | {ref16} | {fmt(b16)} | {ratio16} |")
text = "\n".join(lines) + "\n" + ("\n" + "\n".join(notes) + "\n" if notes else "")
print(text, end="")
if out:
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "results.json.partial"), "w") as f:
        json.dump({"header": header, "rows": table}, f, indent=1)
    with open(os.path.join(out, "table.md.partial"), "w") as f:
        f.write("# The project beside the reference implementations, like against like\n\n" + header + "\n\n" + text)
    for name in ("results.json", "table.md"):
        os.replace(os.path.join(out, name + ".partial"), os.path.join(out, name))
EOF
