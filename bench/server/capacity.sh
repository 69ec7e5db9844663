#!/usr/bin/env bash
# The detector's capacity study, speed half: decode + detect frames/s at 320x240, batch 1, LibTorch,
# for each backbone the trainer offers (ResNet-18 at widths 0.25 / 0.5 / 1.0, ResNet-50), each
# exported from freshly initialised weights (the graph's cost does not depend on the weights: the
# ROI head runs on a fixed number of proposals). The baseline is the shipped detector, measured in
# the same run. Run on an otherwise idle machine; usage:
#   bench/server/capacity.sh [BUILD_DIR=build/release] [WORK=/tmp/edgegrasp-capacity]
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${1:-build/release}
WORK=${2:-/tmp/edgegrasp-capacity}
PY=/usr/bin/python3
BENCH=$BUILD/bench/server/bench_decode_detect
[ -x "$BENCH" ] || { echo "capacity: $BENCH missing (cmake --build --preset release --target bench_decode_detect)" >&2; exit 2; }
mkdir -p "$WORK"
PYTHONPATH=. $PY - "$WORK" <<'PYEOF'
import pathlib, sys, torch
from training.detector.config import DetectorConfig
from training.detector.model import GraspDetector
from training.detector.train import save_checkpoint
work = pathlib.Path(sys.argv[1])
torch.manual_seed(0)
for name, backbone, width in (("resnet18_w0.25", "resnet18", 0.25), ("resnet18_w0.5", "resnet18", 0.5),
                              ("resnet18_w1.0", "resnet18", 1.0), ("resnet50", "resnet50", 1.0)):
    model = GraspDetector(DetectorConfig(backbone=backbone, width=width))
    params = sum(p.numel() for p in model.parameters()) / 1e6
    print(f"{name}: {params:.2f} M parameters", flush=True)
    save_checkpoint(work / f"{name}.pt", model, {}, 0, 0.0, [])
PYEOF
run() {  # run DETECTOR_DIR -> frames/s (median of 3 repetitions)
  EDGEGRASP_BENCH_DETECTOR=$1 "$BENCH" --benchmark_filter='BM_DecodeDetect_Torch/1/' \
    --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
    --benchmark_out="$WORK/bench.json" --benchmark_out_format=json >/dev/null 2>&1
  $PY -c 'import json, sys
print(next(b["items_per_second"] for b in json.load(open(sys.argv[1]))["benchmarks"]
           if b.get("aggregate_name") == "median"))' "$WORK/bench.json"
}
declare -A fps
fps[shipped]=$(run models/detector)
for name in resnet18_w0.25 resnet18_w0.5 resnet18_w1.0 resnet50; do
  # The exporter writes the TorchScript graphs first, then checks the ONNX ones with OpenCV DNN,
  # which refuses an untrained graph (a leading Identity node); LibTorch needs only the former.
  $PY -m training.detector.export --checkpoint "$WORK/$name.pt" --out "$WORK/$name" \
    --golden "$WORK/${name}_golden" >"$WORK/$name.export.log" 2>&1 || true
  [ -s "$WORK/$name/backbone_rpn.pt" ] && [ -s "$WORK/$name/roi_head.pt" ] ||
    { echo "capacity: export of $name failed: $WORK/$name.export.log" >&2; exit 1; }
  fps[$name]=$(run "$WORK/$name")
done
echo
echo "decode + detect, 320x240, batch 1, LibTorch, $(nproc) cores (median of 3):"
for name in shipped resnet18_w0.25 resnet18_w0.5 resnet18_w1.0 resnet50; do
  $PY -c 'import sys
n, f, b = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
verdict = "met" if f >= 27 else "missed"
print(f"{n:<16} {f:7.2f} frames/s  {f / b:5.2f}x shipped  target 27: {verdict}")' \
    "$name" "${fps[$name]}" "${fps[shipped]}"
done
