#!/bin/bash
# Retrains the committed edge checkpoint (docs/synthetic.md, "Training"): renders the dataset with
# sqhoi-synth (seed 1, 250 training + 8 test clips per action), trains on S0 and exports to models/trained/edge.
#   bash models/train_edge.sh [BUILD_DIR] [extra train.py arguments]
# SQHOI_TRAIN_SPLIT=S1 (or S2) trains a held-out-object split into BUILD_DIR/edge_S1 instead of
# replacing the committed S0 checkpoint. SQHOI_TRAIN_PER_ACTION=N (default 250) renders N training
# clips per action into BUILD_DIR/synth_edge_N and trains into BUILD_DIR/edge_N (S0) instead; later
# train.py arguments override earlier ones (e.g. --epochs 8). Low priority, one thread: the machine is shared.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=build/release
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
  BUILD=$1
  shift
fi
PER_ACTION=${SQHOI_TRAIN_PER_ACTION:-250}
case "$PER_ACTION" in
  '' | *[!0-9]*) echo "train_edge.sh: SQHOI_TRAIN_PER_ACTION must be a number of clips, found '$PER_ACTION'" >&2; exit 2 ;;
esac
layout=""
[ "$PER_ACTION" = 250 ] || layout=_$PER_ACTION  # the committed checkpoint's layout keeps its paths
SPLIT=${SQHOI_TRAIN_SPLIT:-S0}
case "$SPLIT" in
  S0) default_out=models/trained/edge ;;
  S1 | S2) default_out=$BUILD/edge_$SPLIT ;;
  *) echo "train_edge.sh: SQHOI_TRAIN_SPLIT must be S0, S1 or S2, found '$SPLIT'" >&2; exit 2 ;;
esac
[ -z "$layout" ] || default_out=$BUILD/edge${layout}$([ "$SPLIT" = S0 ] || echo "_$SPLIT")
DATA=${SQHOI_SYNTH_DATA:-$BUILD/synth_edge$layout}
OUT=${SQHOI_TRAIN_OUT:-$default_out}
cmake --build "$BUILD" --target sqhoi-synth -j 2
nice -n 19 "$BUILD/tools/synth/sqhoi-synth" dataset --config models/configs/edge.json --out "$DATA" \
  --seed 1 --split-seed 1 --train-per-action "$PER_ACTION" --test-per-action 8
nice -n 19 /usr/bin/python3 models/sqhoi/train.py --config models/configs/edge.json --data "$DATA" --split "$SPLIT" \
  --out "$OUT" --epochs 8 --max-minutes 70 --batch 4 --lr 5e-4 --warmup 100 --seed 1 --threads 1 --bn train "$@"
