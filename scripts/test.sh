#!/usr/bin/env bash
# The one test command: installs what the tests need, configures, builds and
# runs every ctest suite: the host preset, the libFuzzer harnesses for a
# bounded time each (scripts/fuzz.sh), then the cross stages (aarch64
# under qemu-user, then the Cortex-M55 firmware: link checks, size reports and
# runs on qemu-system-arm), then the command blocks of docs/cross.md from a
# fresh directory (the installed package consumed for x86, aarch64 and the M55).
# The cross stages generate their model packages with the host stage's
# sqhoi-codegen and sqhoi-synth. Usage: bash scripts/test.sh [preset]
# (default: release; SQHOI_SKIP_CROSS=1 skips the cross and docs stages, SQHOI_SKIP_FUZZ=1
# the fuzzers, SQHOI_FUZZ_SECONDS=N runs each harness N s instead of 30).
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"

bash scripts/setup.sh

stage() {
  local name="$1"
  shift
  echo "== sqhoi test stage: $name"
  cmake --preset "$name" "$@"
  cmake --build --preset "$name"
  ctest --preset "$name"
}

stage "$preset"
if [ "${SQHOI_SKIP_FUZZ:-0}" != "1" ]; then
  echo "== sqhoi test stage: fuzz"
  bash scripts/fuzz.sh "${SQHOI_FUZZ_SECONDS:-30}"
fi
if [ "${SQHOI_SKIP_CROSS:-0}" != "1" ]; then
  tools=("-DSQHOI_CODEGEN_EXECUTABLE=$PWD/build/$preset/codegen/sqhoi-codegen"
         "-DSQHOI_SYNTH_EXECUTABLE=$PWD/build/$preset/tools/synth/sqhoi-synth")
  stage aarch64 "${tools[@]}"
  stage cortex-m "${tools[@]}"
  # docs/cross.md as a user runs it, every command block verbatim from a fresh
  # directory: host tools, per-target installs, cross/consumer on x86, aarch64
  # and the Cortex-M55 against one golden (scripts/run_doc_blocks.sh).
  echo "== sqhoi test stage: docs/cross.md"
  bash scripts/run_doc_blocks.sh docs/cross.md build/docs-cross --cmake-sources cross/consumer/CMakeLists.txt
fi
