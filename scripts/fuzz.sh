#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang, ASan + UBSan, -DEXO_FUZZ=ON) and runs
# each for SECONDS (default 60) on a temporary copy of its seed corpus.
# Usage: scripts/fuzz.sh [SECONDS]     EXO_FUZZ_DIR=DIR builds in DIR instead of build-fuzz/.
# Prints one line per target; a crashing input is left in BUILD/crashes/TARGET/ and the
# script exits 1 when any target crashed (2 when the build fails).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
seconds=${1:-60}
build=${EXO_FUZZ_DIR:-$root/build-fuzz}
jobs=$(nproc 2>/dev/null || echo 2)
rss_limit_mb=2048
timeout_s=30
# Longest input per target, bytes: past the tokenizer's 4096-byte line limit, and
# large enough for multi-line files and traces.
declare -A max_len=([tokenizer]=8192 [dispatcher]=8192 [protocol]=32768 [profile]=65536
                    [trace_reader]=32768)
targets=(tokenizer dispatcher protocol profile trace_reader)

if [ ! -f "$build/CMakeCache.txt" ]; then
  generator=()
  command -v ninja >/dev/null 2>&1 && generator=(-G Ninja)
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DEXO_FUZZ=ON -DEXO_BENCH=OFF >&2 || exit 2
fi
cmake --build "$build" -j "$jobs" --target "${targets[@]/#/fuzz_}" >&2 || exit 2

failed=0
for target in "${targets[@]}"; do
  work=$(mktemp -d)
  cp -R "$root/tests/fuzz/corpus/$target/." "$work/"
  seeds=$(find "$work" -type f | wc -l)
  crashes="$build/crashes/$target"
  mkdir -p "$crashes"
  log="$build/fuzz_$target.log"
  rc=0
  "$build/tests/fuzz/fuzz_$target" "$work" -max_total_time="$seconds" -max_len="${max_len[$target]}" \
    -rss_limit_mb="$rss_limit_mb" -timeout="$timeout_s" -artifact_prefix="$crashes/" \
    -print_final_stats=1 >"$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  grown=$(find "$work" -type f | wc -l)
  rm -rf "$work"
  if [ "$rc" -eq 0 ]; then
    echo "fuzz $target: ok, ${execs:-?} runs in ${seconds}s, corpus $seeds -> $grown inputs"
  else
    failed=1
    artifact=$(sed -n 's/.*Test unit written to \(.*\)$/\1/p' "$log" | tail -1)
    echo "fuzz $target: FAILED (exit $rc), ${execs:-?} runs; input: ${artifact:-none}; log: $log"
  fi
done
exit "$failed"
