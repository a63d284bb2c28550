#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite; exits non-zero on any failure.
#   scripts/test.sh            the suite, then the runtime tests under ThreadSanitizer
#   scripts/test.sh --asan     the suite built with AddressSanitizer + UBSan
#   scripts/test.sh --quick    the suite only (no sanitizer build)
#   scripts/test.sh --tsan     the runtime tests under ThreadSanitizer only
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
mode=${1:-all}
"$root/scripts/setup.sh"
jobs=$(nproc 2>/dev/null || echo 2)
run_ctest() { ctest --test-dir "$1" --output-on-failure -j "$jobs" "${@:2}"; }
case "$mode" in
  --asan)
    "$root/scripts/build.sh" "$root/build-asan" -DEXO_SANITIZE=ON -DEXO_BENCH=OFF
    ASAN_OPTIONS=detect_leaks=1 run_ctest "$root/build-asan" ;;
  --quick)
    "$root/scripts/build.sh" "$root/build"
    run_ctest "$root/build" ;;
  --tsan)
    EXO_TARGET=test_runtime "$root/scripts/build.sh" "$root/build-tsan" -DEXO_TSAN=ON -DEXO_BENCH=OFF
    TSAN_OPTIONS=halt_on_error=1 run_ctest "$root/build-tsan" -L tsan ;;
  all)
    "$root/scripts/build.sh" "$root/build"
    run_ctest "$root/build"
    EXO_TARGET=test_runtime "$root/scripts/build.sh" "$root/build-tsan" -DEXO_TSAN=ON -DEXO_BENCH=OFF
    TSAN_OPTIONS=halt_on_error=1 run_ctest "$root/build-tsan" -L tsan ;;
  *) echo "usage: scripts/test.sh [--quick|--asan|--tsan]" >&2; exit 64 ;;
esac
