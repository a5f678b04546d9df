#!/bin/bash
# Gathers what tools/gpu/run.sh needs on a machine that has only a LibTorch, CMake and a compiler into
# device/ (git-ignored, about 10 MB): the header-only libraries the LibTorch parts include (Eigen,
# nlohmann/json, CLI11, spdlog, fmt: Debian's, which tools/setup.sh installed), the revision of this tree, and
# the files of the reference implementations that reference_bench.py imports (from checkouts you provide).
# Then carry device/ along with the tree (an ignored path: name it) and run tools/gpu/run.sh there.
#
#   tools/gpu/prepare.sh --curl DIR --scsfm DIR
set -euo pipefail
cd "$(dirname "$0")/../.."
usage() { sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//' >&"${2:-1}"; exit "$1"; }
CURL="" SCSFM=""
while [ $# -gt 0 ]; do
  case "$1" in
    --curl) CURL="$2"; shift 2 ;;
    --scsfm) SCSFM="$2"; shift 2 ;;
    -h|--help) usage 0 ;;
    *) echo "prepare.sh: unknown argument '$1'" >&2; usage 2 2 ;;
  esac
done
[ -f "$CURL/curl_sac.py" ] || { echo "prepare.sh: --curl '$CURL': no curl_sac.py there (a CURL checkout?)" >&2; exit 2; }
[ -f "$SCSFM/models/DispResNet.py" ] || { echo "prepare.sh: --scsfm '$SCSFM': no models/DispResNet.py there (an SC-SfMLearner checkout?)" >&2; exit 2; }
for h in /usr/include/eigen3/Eigen /usr/include/nlohmann /usr/include/CLI /usr/include/spdlog /usr/include/fmt; do
  [ -e "$h" ] || { echo "prepare.sh: $h missing (tools/setup.sh installs it)" >&2; exit 1; }
done
rm -rf device.partial
mkdir -p device.partial/headers/eigen3 device.partial/curl device.partial/scsfm
cp -r /usr/include/eigen3/Eigen device.partial/headers/eigen3/
cp -r /usr/include/nlohmann /usr/include/CLI /usr/include/spdlog /usr/include/fmt device.partial/headers/
cp "$CURL"/*.py device.partial/curl/
cp "$SCSFM"/*.py device.partial/scsfm/  # loss_functions.py and the inverse_warp.py it imports
cp -r "$SCSFM"/models device.partial/scsfm/
rev=$(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)
[ -z "$(git status --porcelain --untracked-files=no 2>/dev/null)" ] || rev="$rev-dirty"
echo "$rev" > device.partial/revision
rm -rf device && mv device.partial device
echo "prepare.sh: device/ ($(du -sh device | cut -f1)) at revision $rev; carry it and run tools/gpu/run.sh there"
