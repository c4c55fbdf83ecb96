#!/bin/bash
# Retrains the committed edge checkpoint (docs/synthetic.md, "Training"): renders the dataset with
# sqhoi-synth (seed 1, 150 training + 8 test clips per action), trains on S0 and exports to models/trained/edge.
#   bash models/train_edge.sh [BUILD_DIR] [extra train.py arguments]
# SQHOI_TRAIN_SPLIT=S1 (or S2) trains a held-out-object split into BUILD_DIR/edge_S1 instead of
# replacing the committed S0 checkpoint. Low priority, one thread: the machine is shared.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=build/release
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
  BUILD=$1
  shift
fi
SPLIT=${SQHOI_TRAIN_SPLIT:-S0}
case "$SPLIT" in
  S0) default_out=models/trained/edge ;;
  S1 | S2) default_out=$BUILD/edge_$SPLIT ;;
  *) echo "train_edge.sh: SQHOI_TRAIN_SPLIT must be S0, S1 or S2, found '$SPLIT'" >&2; exit 2 ;;
esac
DATA=${SQHOI_SYNTH_DATA:-$BUILD/synth_edge}
OUT=${SQHOI_TRAIN_OUT:-$default_out}
cmake --build "$BUILD" --target sqhoi-synth -j 2
nice -n 19 "$BUILD/tools/synth/sqhoi-synth" dataset --config models/configs/edge.json --out "$DATA" \
  --seed 1 --split-seed 1 --train-per-action 150 --test-per-action 8
nice -n 19 /usr/bin/python3 models/sqhoi/train.py --config models/configs/edge.json --data "$DATA" --split "$SPLIT" \
  --out "$OUT" --epochs 9 --max-minutes 50 --batch 4 --lr 5e-4 --warmup 100 --seed 1 --threads 1 --bn train "$@"
