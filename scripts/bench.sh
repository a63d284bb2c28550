#!/usr/bin/env bash
# Measures the performance figures of performance.md: installs what is missing
# (setup.sh), builds (build.sh), runs build/exoctl_bench and prints its table, or with
# --json one JSON object on stdout (everything else goes to stderr).
# Usage: scripts/bench.sh [--json] [--json-to PATH] [--quick]
#   --json-to PATH  also write the JSON object of the same run to PATH
#   --quick  shorter measurements, 3 repetitions (5 of the real-time ones): a smoke run of
#            about two minutes; the full run takes about 20 (the real-time figures need
#            root for SCHED_FIFO and mlockall, and cyclictest from rt-tests)
# EXO_BENCH_BUILD_DIR overrides the build directory (default: build).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${EXO_BENCH_BUILD_DIR:-$root/build}
bench_args=()
while [ $# -gt 0 ]; do
  arg=$1
  shift
  case "$arg" in
    --json | --quick) bench_args+=("$arg") ;;
    --json-to)
      if [ $# -eq 0 ]; then
        echo "bench.sh: --json-to needs a path" >&2
        exit 64
      fi
      bench_args+=(--json-to "$1")
      shift
      ;;
    -h | --help)
      sed -n 's/^# \{0,1\}//;2,10p' "$0"
      exit 0
      ;;
    *)
      echo "bench.sh: unknown option '$arg' (--json, --json-to PATH, --quick)" >&2
      exit 64
      ;;
  esac
done

cd "$root"
"$root/scripts/setup.sh"
cache="$build/CMakeCache.txt"
if [ -f "$cache" ] && grep -Eq '^EXO_(SANITIZE|TSAN):BOOL=ON' "$cache"; then
  echo "bench.sh: $build is a sanitizer build; its timings mean nothing (set EXO_BENCH_BUILD_DIR to another directory)" >&2
  exit 1
fi
# The benchmark needs only its own target: a failure elsewhere in the tree (say a test
# being written) is reported but does not stop it.
if ! "$root/scripts/build.sh" "$build" -DEXO_BENCH=ON; then
  echo "bench.sh: warning: the full build failed; building exoctl_bench alone" >&2
  cmake --build "$build" --target exoctl_bench -j "$(nproc 2>/dev/null || echo 2)" >&2
fi
if [ ! -x "$build/exoctl_bench" ]; then
  echo "bench.sh: $build/exoctl_bench was not built" >&2
  exit 1
fi
if grep -q '^CMAKE_BUILD_TYPE:STRING=Debug$' "$cache"; then
  echo "bench.sh: warning: $build is a Debug build" >&2
fi

shown_build=${build#"$root"/}
bench_args+=(--profile profiles/hpulse.json --flexos-profile profiles/flexos.json)
exec "$build/exoctl_bench" "${bench_args[@]}" \
  --command "scripts/setup.sh" \
  --command "scripts/build.sh $shown_build -DEXO_BENCH=ON" \
  --command "$shown_build/exoctl_bench ${bench_args[*]}"
