#!/usr/bin/env bash
# `make models`: retrains (resuming from the committed checkpoints) and re-exports every shipped
# model, then re-measures them. CPU-bound and long: each trainer runs until its step budget.
#   CODEC_STEPS     total codec steps to reach (default 20000)
#   DETECTOR_STEPS  total detector steps to reach (default 12000; the lr drops x0.1 at 80 %)
#   DEVICE          cpu (default) or cuda
set -euo pipefail
cd "$(dirname "$0")/.."
PY=/usr/bin/python3
export LD_PRELOAD=libtcmalloc_minimal.so.4
DEVICE=${DEVICE:-cpu}

echo "== codec: train (resume), export"
nice -n 19 $PY -m training.codec.train --resume --device "$DEVICE" --steps "${CODEC_STEPS:-20000}"
$PY -m training.codec.export --ckpt training/checkpoints/codec/latest.pt --out models/codec \
  --golden models/golden/trained

echo "== detector: train (resume), export"
nice -n 19 $PY -m training.detector.train --resume --device "$DEVICE" --width 0.25 --batch 4 \
  --steps "${DETECTOR_STEPS:-12000}" --save-every 50 --eval-every 150 --eval-images 50
$PY -m training.detector.export --checkpoint training/checkpoints/detector/last.pt
$PY -m training.detector.history_table --card models/detector/MODEL_CARD.md --every 1200

echo "== measure: codec RD vs JPEG/WebP/JPEG 2000/AVIF, grasp accuracy through the codec, model card"
cmake --preset release >/dev/null
cmake --build --preset release -j"${JOBS:-2}" --target edgegrasp-eval-grasps edgegrasp-scenes
for set in synth_test_single synth_test_clutter; do  # the detector card's C++ figures
  echo "-- detector on $set (200 held-out images, C++ evaluator)"
  build/release/detect/tools/edgegrasp-eval-grasps --data "training/data/cache/$set" \
    --model models/detector
done
$PY -m training.codec.evaluate --models models/codec --size 240x320 --out models/codec/eval_240x320
$PY -m training.codec.evaluate --models models/codec --size 150x210 --out models/codec/eval_150x210
$PY -m training.codec.grasp_accuracy --models models/codec --out models/codec/grasp_accuracy
$PY -m training.codec.model_card --models models/codec --eval models/codec/eval_240x320 \
  --eval models/codec/eval_150x210 --grasp models/codec/grasp_accuracy

echo "== random-weight golden vectors (fixed seed; must still match)"
$PY -m training.codec.golden --out models/golden --check
