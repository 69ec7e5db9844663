#!/usr/bin/env bash
# `make models`: retrains (resuming from the committed checkpoints) and re-exports every shipped
# model, then re-measures them. CPU-bound and long: each trainer runs until its step budget.
#   CODEC_STEPS     total codec steps to reach (default 20000)
#   CODEC_V2_STEPS  total codec v2 steps to reach (default 18489, as shipped; more resumes it)
#   DETECTOR_STEPS  total steps of the detector's generated-scene stage (default 12000; the lr
#                   drops x0.1 at 80 %)
#   RENDER_TRAIN    rendered training scenes to have before fine-tuning (default 250; 4 views each;
#                   ~25 s a scene on one core: the committed archives are unpacked first)
#   DETECTOR_STAGE3_STEPS  the last fine-tune's steps (default 6300, as shipped: lr x0.1 from 80 %)
#   CAPACITY_STUDY  1: also train widths 0.25 and 0.5 from scratch for the card's capacity table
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

echo "== codec v2: train (resume from its checkpoint; v1's encoder and decoder start it), export"
nice -n 19 $PY -m training.codec.train_v2 --init training/checkpoints/codec/latest.pt --resume \
  --threads 1 --batch 4 --crop 128 --renders 400 --scenes 32 --steps "${CODEC_V2_STEPS:-18489}"
$PY -m training.codec.export_v2 --ckpt training/checkpoints/codec_v2/latest.pt --out models/codec_v2

echo "== detector, stage 1: generated scenes (resume)"
nice -n 19 $PY -m training.detector.train --resume --device "$DEVICE" --width 0.25 --batch 4 \
  --steps "${DETECTOR_STEPS:-12000}" --save-every 50 --eval-every 150 --eval-images 50

echo "== rendered scenes: unpack the committed archives, render what is missing (resumable)"
$PY -m training.render.pack --unpack
nice -n 19 $PY -m training.render.render_sets --sets val,test_single,test_clutter,leave_out --quiet
nice -n 19 $PY -m training.render.render_sets --sets train --end "${RENDER_TRAIN:-250}" --quiet

# Stages 2 and 3 fine-tune on rendered + generated scenes (photo tables at three plate sizes) with
# photometric augmentation, as the shipped detector was made; stage 3 keeps every evaluated
# step and the shipped checkpoint is chosen on the validation sets (training.detector.choose).
MIX=(--data synthetic:synth_train_few --data synthetic:synth_train_clutter
     --data synthetic:synth_train_photo_p8 --data synthetic:synth_train_photo_p12
     --data synthetic:synth_train_photo_p18)
echo "== detector, stage 2: fine-tune on rendered + generated scenes (resume)"
nice -n 19 $PY -m training.detector.train --init training/checkpoints/detector/last.pt \
  --out training/checkpoints/detector_v2 --augment --rescan-every 250 --steps 5000 --batch 4 \
  --threads 1 --lr 5e-4 --save-every 100 --eval-every 500 --eval-images 60 --resume \
  --data 'render*4:training/data/cache/render/train' "${MIX[@]}" \
  --eval-data render:training/data/cache/render/val --eval-data synthetic:synth_val_photo
echo "== detector, stage 3: fine-tune again, more rendered weight, chosen on validation (resume)"
nice -n 19 $PY -m training.detector.train --init training/checkpoints/detector_v2/last.pt \
  --out training/checkpoints/detector_v3 --augment --rescan-every 500 \
  --steps "${DETECTOR_STAGE3_STEPS:-6300}" --batch 4 --threads 1 --lr 5e-4 --save-every 100 \
  --eval-every 750 --eval-images 100 --keep-evals --resume \
  --data 'render*6:training/data/cache/render/train' "${MIX[@]}" \
  --eval-data render:training/data/cache/render/val --eval-data synthetic:synth_val_photo \
  --eval-data synthetic:synth_val_single --eval-data synthetic:synth_val_clutter
chosen=$($PY -m training.detector.choose training/checkpoints/detector_v3)
echo "== detector: export $chosen"
$PY -m training.detector.export --checkpoint "$chosen"
$PY -m training.detector.history_table --card models/detector/MODEL_CARD.md --every 1200

if [ "${CAPACITY_STUDY:-0}" = 1 ]; then
  # The capacity study's accuracy half: widths 0.25 and 0.5 from scratch on stage 3's data, the
  # same steps, batch, lr and seed, compared on validation (the speed half: bench/server/capacity.sh).
  for w in 0.25 0.5; do
    nice -n 19 $PY -m training.detector.train --out training/checkpoints/capacity/w$w --width $w \
      --augment --rescan-every 500 --steps 3000 --batch 4 --threads 1 --lr 1e-3 --save-every 100 \
      --eval-every 1000 --eval-images 100 --resume --seed 0 \
      --data 'render*6:training/data/cache/render/train' "${MIX[@]}" \
      --eval-data render:training/data/cache/render/val --eval-data synthetic:synth_val_photo \
      --eval-data synthetic:synth_val_single --eval-data synthetic:synth_val_clutter
  done
  $PY -m training.detector.capacity --card models/detector/MODEL_CARD.md \
    --run "shipped (stage 3, step 6000)=training/checkpoints/detector_v3@6000" \
    --run "ResNet-18 width 0.25=training/checkpoints/capacity/w0.25" \
    --run "ResNet-18 width 0.5=training/checkpoints/capacity/w0.5"
fi

echo "== measure: codec RD vs JPEG/WebP/JPEG 2000/AVIF, grasp accuracy through the codec, model card"
cmake --preset release >/dev/null
cmake --build --preset release -j"${JOBS:-2}" --target edgegrasp-eval-grasps edgegrasp-scenes
# the detector card's in-domain, rendered and leave-out table (C++ evaluator)
$PY -m training.detector.ood_report --model shipped=models/detector --out models/detector/ood
$PY -m training.codec.evaluate --models models/codec --size 240x320 --out models/codec/eval_240x320
$PY -m training.codec.evaluate --models models/codec --size 150x210 --out models/codec/eval_150x210
$PY -m training.codec.grasp_accuracy --models models/codec --out models/codec/grasp_accuracy
R=training/data/cache/render  # the detector through the codec on the rendered held-out sets
$PY -m training.codec.grasp_accuracy --models models/codec --points 1,2 \
  --sets $R/test_single:200,$R/test_clutter:200,$R/leave_out:200 --out models/detector/through_codec
$PY -m training.codec.model_card --models models/codec --eval models/codec/eval_240x320 \
  --eval models/codec/eval_150x210 --grasp models/codec/grasp_accuracy
# codec v2 on the unseen photos (photos.UNSEEN, lomiri-wallpapers), v1 beside it, both sizes
for hw in 240x320 150x210; do
  $PY -m training.codec.evaluate --models models/codec_v2 --images unseen --size $hw \
    --out models/codec_v2/eval_unseen_$hw
  $PY -m training.codec.evaluate --models models/codec --images unseen --size $hw \
    --out models/codec/eval_unseen_$hw
done
$PY -m training.codec.grasp_accuracy --models models/codec_v2 --sets render:test_clutter:100 \
  --out models/codec_v2/grasp_accuracy
$PY -m training.codec.model_card --models models/codec_v2 \
  --eval models/codec_v2/eval_unseen_240x320 --eval models/codec_v2/eval_unseen_150x210 \
  --v1-eval models/codec/eval_unseen_240x320 --v1-eval models/codec/eval_unseen_150x210 \
  --grasp models/codec_v2/grasp_accuracy --log training/checkpoints/codec_v2/train_log.csv

echo "== random-weight golden vectors (fixed seed; must still match)"
$PY -m training.codec.golden --out models/golden --check
$PY -m training.codec.golden_v2 --check
