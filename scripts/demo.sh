#!/usr/bin/env bash
# The main job: installs what the build needs, configures, builds everything
# (codegen, the packages, tools) and streams a sqhoi-synth test clip frame by
# frame through the trained quantized edge model (edge_trained_16x8: int8
# weights, int16 backbone activations), printing per-frame
# predictions and latency, and writes overlay PNGs (predicted superquadric and
# hands, predicted vs true action), overlay.avi (the same frames as a video), strip.png and latency.png to
# build/release/demo_overlay. Extra arguments go to sqhoi-demo
# (e.g. --action 5, --seed 42, --video FILE, --clip FILE, --model edge_trained).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake --preset release
cmake --build --preset release
build/release/tools/sqhoi-demo --overlay build/release/demo_overlay "$@"
