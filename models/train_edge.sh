#!/bin/bash
# Retrains the committed edge checkpoint (docs/synthetic.md, "Training"): renders the dataset with
# sqhoi-synth (seed 1, 150 training + 8 test clips per action), trains on S0 and exports to models/trained/edge.
#   bash models/train_edge.sh [BUILD_DIR] [extra train.py arguments]
# Low priority, one thread: the machine is shared.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build/release}
shift || true
DATA=${SQHOI_SYNTH_DATA:-$BUILD/synth_edge}
OUT=${SQHOI_TRAIN_OUT:-models/trained/edge}
cmake --build "$BUILD" --target sqhoi-synth -j 2
nice -n 19 "$BUILD/tools/synth/sqhoi-synth" dataset --config models/configs/edge.json --out "$DATA" \
  --seed 1 --split-seed 1 --train-per-action 150 --test-per-action 8
nice -n 19 /usr/bin/python3 models/sqhoi/train.py --config models/configs/edge.json --data "$DATA" --split S0 \
  --out "$OUT" --epochs 9 --max-minutes 50 --batch 4 --lr 5e-4 --warmup 100 --seed 1 --threads 1 --bn train "$@"
