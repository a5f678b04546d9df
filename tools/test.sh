#!/usr/bin/env bash
# The test command: installs dependencies, configures (Release, tests on), builds and runs ctest.
#   tools/test.sh              the suite
#   tools/test.sh --sanitize   the same under AddressSanitizer + UBSan (build-sanitize/, no tcmalloc)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
sanitize=0
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize=1 ;;
    -h|--help) sed -n '2,4p' "$0"; exit 0 ;;
    *) echo "tools/test.sh: unknown option $arg" >&2; exit 2 ;;
  esac
done

tools/setup.sh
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
cd "$build"
ctest --output-on-failure --parallel "$(nproc)"
