#!/usr/bin/env bash
# Installs every Debian package the project needs. Idempotent: packages already present are skipped,
# so a second run costs a few dpkg queries and no network.
#   tools/setup.sh           what building, testing and the pipeline need
#   tools/setup.sh --slurm   also a single-node Slurm cluster's (tools/slurm_local.sh; the Slurm workflow test)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config ccache git
  libtorch-dev
  libfcl-dev libassimp-dev libembree-dev
  libopencv-dev libeigen3-dev
  libhdf5-dev hdf5-tools
  libsqlite3-dev sqlite3 libxml2-utils
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libyaml-cpp-dev nlohmann-json3-dev libspdlog-dev
  libopenblas0-openmp libtcmalloc-minimal4
  clang libclang-rt-14-dev  # the libFuzzer targets of tools/test.sh --sanitize
  snakemake graphviz procps  # the workflow (tools/pipeline.sh) and its DAG picture
  libprotobuf-dev protobuf-compiler python3-protobuf  # TensorBoard event files, and the test's independent decoder
  chromium fonts-dejavu-core  # the report checked in a real browser (tests/tools/report_browser_check.sh)
  sshfs openssh-sftp-server  # a network file system the registry test mounts (tests/workflow/shared_fs_test.sh)
  python3-torch python3-torchvision  # tools/torch_weights.py, and the weight tests' Python side (the same libtorch)
)
for arg in "$@"; do
  case "$arg" in
    --slurm) packages+=(slurmctld slurmd slurm-client slurmdbd munge mariadb-server) ;;
    *) echo "tools/setup.sh: unknown option $arg" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

if [ "$(id -u)" -eq 0 ]; then sudo=(); else sudo=(sudo); fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
