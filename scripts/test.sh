#!/usr/bin/env bash
# The one test command: installs what the tests need, configures, builds and
# runs every ctest suite: the host preset, the libFuzzer harnesses for a
# bounded time each (scripts/fuzz.sh), then the cross stages (aarch64
# under qemu-user, then the Cortex-M55 firmware: link checks, size reports and
# runs on qemu-system-arm). The cross stages generate their model packages
# with the host stage's sqhoi-codegen. Usage: bash scripts/test.sh [preset]
# (default: release; SQHOI_SKIP_CROSS=1 skips the cross stages, SQHOI_SKIP_FUZZ=1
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
  codegen="-DSQHOI_CODEGEN_EXECUTABLE=$PWD/build/$preset/codegen/sqhoi-codegen"
  stage aarch64 "$codegen"
  stage cortex-m "$codegen"
fi
