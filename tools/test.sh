#!/usr/bin/env bash
# The test command: installs dependencies, configures (Release, tests on), builds and runs ctest.
#   tools/test.sh              the suite
#   tools/test.sh --sanitize   the same under AddressSanitizer + UBSan (build-sanitize/, no tcmalloc), then
#                              the libFuzzer targets (build-fuzz/, clang) for DCUPRL_FUZZ_SECONDS each (60)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
sanitize=0
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    -h|--help) sed -n '2,5p' "$0"; exit 0 ;;
    *) echo "tools/test.sh: unknown option $arg" >&2; exit 2 ;;
  esac
done

# As root the Slurm workflow test brings up a single-node cluster: its packages too (a user's test skips it).
if [ "$(id -u)" -eq 0 ]; then tools/setup.sh --slurm; else tools/setup.sh; fi
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ "$sanitize" = 1 ]; then
  build=build-sanitize
  cmake -S . -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDCUPRL_SANITIZE=ON \
    -DDCUPRL_BUILD_TESTS=ON -DDCUPRL_BUILD_BENCHMARKS=OFF
  # LibTorch and other system libraries are not instrumented (DESIGN.md).
  export ASAN_OPTIONS=detect_leaks=0:detect_container_overflow=0
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
else
  build=build
  cmake -S . -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DDCUPRL_BUILD_TESTS=ON
fi
start=$(date +%s)
cmake --build "$build" --parallel "$(nproc)"
echo "test.sh: build took $(( $(date +%s) - start )) s"
(cd "$build" && ctest --output-on-failure --parallel "$(nproc)")

if [ "$sanitize" = 1 ]; then
  # The world/config YAML and the sequences reader under libFuzzer, from the corpus in tests/fuzz/corpus/
  # (new inputs go to a scratch folder, not into the repository); a finding fails the run.
  CC=clang CXX=clang++ cmake -S . -B build-fuzz "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DDCUPRL_SANITIZE=ON \
    -DDCUPRL_FUZZ=ON -DDCUPRL_BUILD_TESTS=OFF -DDCUPRL_BUILD_BENCHMARKS=OFF
  cmake --build build-fuzz --parallel "$(nproc)" --target fuzz_world_yaml fuzz_sequences_reader
  for target in world_yaml sequences_reader; do
    scratch=$(mktemp -d)
    echo "test.sh: fuzz_$target for ${DCUPRL_FUZZ_SECONDS:-60} s"
    (cd "$scratch" && "$root/build-fuzz/tests/fuzz/fuzz_$target" -max_total_time="${DCUPRL_FUZZ_SECONDS:-60}" \
      -max_len=4096 "$scratch" "$root/tests/fuzz/corpus/$target")
    rm -rf "$scratch"
  done
fi
