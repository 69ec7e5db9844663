#!/usr/bin/env bash
# `make models`: retrains (resuming from the committed checkpoints) and re-exports every shipped
# model, then re-measures them. CPU-bound and long: each trainer runs until its step budget.
#   CODEC_STEPS     total codec steps to reach (default 20000)
#   DETECTOR_STEPS  total detector steps to reach (default 20000)
#   DEVICE          cpu (default) or cuda
set -euo pipefail
cd "$(dirname "$0")/.."
PY=/usr/bin/python3
export LD_PRELOAD=libtcmalloc_minimal.so.4
DEVICE=${DEVICE:-cpu}

echo "== codec: train (resume), export, evaluate, model card"
nice -n 19 $PY -m training.codec.train --resume --device "$DEVICE" --steps "${CODEC_STEPS:-20000}"
$PY -m training.codec.export --ckpt training/checkpoints/codec/latest.pt --out models/codec \
  --golden models/golden/trained
$PY -m training.codec.evaluate --models models/codec --size 240x320 --out models/codec/eval_240x320
$PY -m training.codec.model_card --models models/codec --eval models/codec/eval_240x320

echo "== detector: train (resume), export"
nice -n 19 $PY -m training.detector.train --resume --device "$DEVICE" --width 0.25 --batch 4 \
  --steps "${DETECTOR_STEPS:-20000}" --save-every 50 --eval-every 150 --eval-images 50
$PY -m training.detector.export --checkpoint training/checkpoints/detector/last.pt

echo "== random-weight golden vectors (fixed seed; must still match)"
$PY -m training.codec.golden --out models/golden --check
