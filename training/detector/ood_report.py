"""In-domain, rendered and leave-out accuracy of exported detectors, side by side (the model card's
"Out of domain" table).

    /usr/bin/python3 -m training.detector.ood_report --model shipped=models/detector \\
        --model candidate=/tmp/detector_v3 --out models/detector/ood

Every set is scored by the C++ evaluator (`edgegrasp-eval-grasps`: the server's detector graphs +
`edgegrasp::detect`, rectangle metric 30 deg / Jaccard 0.25), which prints image-wise top-1 and
top-5, per-object accuracy, the share of images with no grasp and why each wrong best grasp is
wrong. Validation sets are the ones checkpoints are chosen on; test sets are never used to choose.
Rendered sets are read from the render cache (training/render: `python3 -m training.render.pack
--unpack` and `render_sets` fill it); generated sets are made by `edgegrasp-scenes` when missing.
Writes results.json and table.md to --out.
"""

from __future__ import annotations

import argparse
import pathlib

from training.common.eval_grasps import FAILURES, evaluate, find_evaluator
from training.common.report import write_report

REPO = pathlib.Path(__file__).resolve().parents[2]
RENDER_CACHE = REPO / "training" / "data" / "cache" / "render"

# (role, label, KIND:NAME): the card's rows, in order.
SETS = (
    ("validation", "rendered val", "render:val"),
    ("validation", "generated, photo tables", "synthetic:synth_val_photo"),
    ("validation", "generated single, seed 8001", "synthetic:synth_val_single"),
    ("validation", "generated clutter, seed 8002", "synthetic:synth_val_clutter"),
    ("test", "rendered single object", "render:test_single"),
    ("test", "rendered clutter, 5-12 objects", "render:test_clutter"),
    ("test", "rendered leave-out: tape rings, spatulas, mypaint textures", "render:leave_out"),
    ("test", "generated single", "synthetic:synth_test_single"),
    ("test", "generated clutter", "synthetic:synth_test_clutter"),
)

def set_folder(spec: str) -> pathlib.Path:
    kind, name = spec.split(":", 1)
    if kind == "render":
        folder = RENDER_CACHE / name
        if not folder.is_dir():
            raise FileNotFoundError(f"{folder} missing: unpack (training.render.pack --unpack) or "
                                    f"render it (training.render.render_sets --sets {name})")
        return folder
    if kind == "synthetic":
        from training.detector import synthetic
        return synthetic.ensure(name)
    return pathlib.Path(name)


def table_md(res: dict) -> str:
    models = list(res["models"])
    head = "| set (images) | " + " | ".join(
        f"{m}: top-1 / per object / no grasp (top-5)" for m in models) + " |"
    lines = [head, "|---|" + "---|" * len(models)]
    for s in res["sets"]:
        cells = []
        for m in models:
            r = s["results"][m]
            cells.append(f"{r['top1']:.2f} % / {r['per_object']:.2f} % / {r['no_grasp']:.2f} % "
                         f"({r['top5']:.2f} %)")
        n = int(next(iter(s["results"].values()))["images"])
        lines.append(f"| {s['role']}: {s['label']} ({n}) | " + " | ".join(cells) + " |")
    lines += ["", "Why the best grasp is wrong (counts of images: " + ", ".join(FAILURES) + "):", ""]
    for s in res["sets"]:
        if s["role"] != "test":
            continue
        parts = []
        for m in models:
            f = s["results"][m]["failures"]
            parts.append(f"{m} " + " / ".join(str(f[k]) for k in FAILURES))
        lines.append(f"- {s['label']}: " + "; ".join(parts))
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--model", action="append", required=True, help="LABEL=DIR of an exported detector")
    ap.add_argument("--sets", default=None, help="comma list of KIND:NAME (default: the card's rows)")
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    models = dict(m.split("=", 1) for m in args.model)
    wanted = args.sets.split(",") if args.sets else None
    rows = [s for s in SETS if wanted is None or s[2] in wanted]
    rows += [("test", w, w) for w in wanted or [] if w not in {s[2] for s in SETS}]
    binary = find_evaluator()
    res = {"models": models, "sets": []}
    for role, label, spec in rows:
        folder = set_folder(spec)
        results = {m: evaluate(binary, folder, d) for m, d in models.items()}
        res["sets"].append(dict(role=role, label=label, spec=spec, folder=str(folder),
                                results=results))
        print(f"{spec}: " + ", ".join(f"{m} {r['top1']:.2f} %" for m, r in results.items()),
              flush=True)
    md = table_md(res)
    write_report(args.out, res, md)
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
