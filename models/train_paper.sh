#!/bin/bash
# Trains the paper-width network (docs/synthetic.md, "Training", "Paper width"): MODEL.md's paper architecture
# (ResNet-18 [64,128,256,512], d 512, 8 heads, FFN 2048, 2 layers) at 64x64, T = 16 (models/configs/paper_64.json).
# Renders the dataset with sqhoi-synth (seed 1, SQHOI_TRAIN_PER_ACTION training + 8 test clips per action), trains
# on S0 as a resumable run and exports the float checkpoint to BUILD_DIR/paper_64.
#   bash models/train_paper.sh [BUILD_DIR] [extra train.py arguments]
# Run it again to continue: rendering keeps the clips on disk, and training resumes from
# BUILD_DIR/paper_64_state/state.pt (written every 10 minutes) with the same schedule, bit for bit. A
# `--max-minutes N` argument pauses the run after N minutes (exit status 3) instead of shortening it.
# Low priority, one thread: the machine is shared.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=build/release
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then
  BUILD=$1
  shift
fi
PER_ACTION=${SQHOI_TRAIN_PER_ACTION:-120}
case "$PER_ACTION" in
  '' | *[!0-9]*) echo "train_paper.sh: SQHOI_TRAIN_PER_ACTION must be a number of clips, found '$PER_ACTION'" >&2; exit 2 ;;
esac
CONFIG=models/configs/paper_64.json
DATA=${SQHOI_SYNTH_DATA:-$BUILD/synth_paper_64_$PER_ACTION}
OUT=${SQHOI_TRAIN_OUT:-$BUILD/paper_64}
STATE=${SQHOI_TRAIN_STATE:-${OUT}_state}
cmake --build "$BUILD" --target sqhoi-synth -j 2
nice -n 19 "$BUILD/tools/synth/sqhoi-synth" dataset --config "$CONFIG" --out "$DATA" \
  --seed 1 --split-seed 1 --train-per-action "$PER_ACTION" --test-per-action 8
nice -n 19 /usr/bin/python3 models/sqhoi/train.py --config "$CONFIG" --data "$DATA" --split S0 --out "$OUT" \
  --state "$STATE" --resume --max-steps 2400 --batch 4 --lr 5e-4 --warmup 100 --seed 1 --threads 1 --bn train "$@"
