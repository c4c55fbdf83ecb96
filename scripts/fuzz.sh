#!/usr/bin/env bash
# Builds the libFuzzer harnesses (cmake --preset fuzz: clang, ASan + UBSan)
# and runs each for SECONDS (default 60) from its committed seed corpus
# (tests/fuzz/corpus/<name>, copied so the run's finds stay out of the tree),
# with a per-input timeout and memory cap. Fails on the first crash, leak,
# sanitizer report or timeout (the reproducer is left in build/fuzz/findings).
# Usage: bash scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz
findings=build/fuzz/findings
mkdir -p "$findings"
for name in safetensors config hand_model synth_config clip plan; do
  corpus=build/fuzz/corpus/$name
  rm -rf "$corpus" && mkdir -p "$corpus" && cp tests/fuzz/corpus/$name/* "$corpus"/
  dict=()
  [ -f tests/fuzz/$name.dict ] && dict=(-dict=tests/fuzz/$name.dict)
  echo "== fuzz_$name: ${seconds} s"
  log=build/fuzz/fuzz_$name.log
  rc=0
  build/fuzz/tests/fuzz/fuzz_$name "$corpus" "${dict[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -artifact_prefix="$findings/$name-" -print_final_stats=1 >"$log" 2>&1 || rc=$?
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb|cov:" "$log" | tail -3 || true
  if [ "$rc" -ne 0 ]; then
    grep -E "ERROR|SUMMARY|Test unit written" "$log" >&2 || true
    echo "fuzz_$name: failed (exit $rc); log $log, reproducer in $findings" >&2
    exit 1
  fi
done
echo "fuzz: every harness ran ${seconds} s without a finding"
