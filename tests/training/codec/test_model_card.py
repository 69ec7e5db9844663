"""The v2 model card renders from measured files only: a synthetic manifest, evaluation and grasp
fixture in the layouts evaluate.py, grasp_accuracy.py and the v2 export write."""

import hashlib
import json

import pytest

from conftest import ROOT  # noqa: F401  (puts the repository on sys.path)
from training.codec import model_card, photos
from training.codec.model_card import CardInputError

SIZES = ((240, 320), (150, 210))


def _point(index, delta, bpp, psnr, mss, luma, pixels):
    base = {c: {"bytes": bpp * pixels / 8 * 1.01, "bpp": bpp * 1.01, "psnr": psnr - 1 - i,
                "ssim": 0.8, "ms_ssim": mss - 0.01, "ms_ssim_luma": luma - 0.02 * (i + 1),
                "all_within_5pct": c != "jpeg2000"}
            for i, c in enumerate(("jpeg", "webp", "jpeg2000", "avif"))}
    return {"index": index, "delta": delta, "model_id": f"{index:016x}",
            "mean": {"bytes": bpp * pixels / 8, "bpp": bpp, "byte_ratio": bpp / 24, "element_ratio": 0.3,
                     "psnr": psnr, "ssim": 0.8, "ms_ssim": mss, "ms_ssim_luma": luma},
            "baselines_at_equal_bytes": base, "images": []}


def _eval(folder, hw, codec, bd, shift=0.0):
    pixels = hw[0] * hw[1]
    res = {"codec": codec, "size_hw": list(hw), "source": photos.UNSEEN_SOURCE,
           "images": [n for _, n in photos.UNSEEN], "bd_window_bpp": [0.1, 0.5],
           "bd_interpolation": "log-rate by PCHIP (fixture)", "wall_s": 12.5,
           "command": f"python3 -m training.codec.evaluate --size {hw[0]}x{hw[1]} (fixture {codec})",
           "operating_points": [_point(0, 1.59, 0.41 + shift, 31.25 + shift, 0.9712, 0.9801, pixels),
                                _point(1, 4.0, 0.17 + shift, 28.5, 0.9433, 0.9522, pixels)],
           "baseline_curves": {c: [] for c in ("jpeg", "webp", "jpeg2000", "avif")},
           "bd_rate_percent": bd}
    folder.mkdir(parents=True)
    (folder / "results.json").write_text(json.dumps(res))
    return str(folder)


def _bd(psnr_webp, luma_webp, luma_avif, other=-5.0):
    bd = {f"{m}_vs_{c}": other for m in ("psnr", "ms_ssim", "ms_ssim_luma")
          for c in ("jpeg", "webp", "jpeg2000", "avif")}
    bd.update({"psnr_vs_webp": psnr_webp, "ms_ssim_luma_vs_webp": luma_webp,
               "ms_ssim_luma_vs_avif": luma_avif, "ms_ssim_vs_jpeg2000": None})
    return bd


def _grasp_row(nbytes, top1, per_object, misses=0):
    return {"bytes": nbytes, "byte_ratio_percent": 100 * nbytes / 230400, "budget_misses": misses,
            "top1": top1, "top1_n": f"{round(top1)}/100", "per_object": per_object,
            "per_object_n": f"{round(per_object * 6.53)}/653"}


@pytest.fixture
def inputs(tmp_path):
    models = tmp_path / "codec_v2"
    models.mkdir()
    points = []
    for k in range(2):
        data = bytes(range(k, k + 200)) * (k + 1)
        (models / f"codec_{k}.egc").write_bytes(data)
        points.append({"index": k, "delta": [1.59, 4.0][k], "model_id": f"{k:016x}",
                       "bundle": f"codec_{k}.egc", "bundle_sha256": hashlib.sha256(data).hexdigest(),
                       "decoder_torchscript": f"decoder_{k}.pt"})
    manifest = {"codec": "v2", "edge_macs_320x240": 412345678, "step": 30123, "train_wall_s": 7200,
                "checkpoint": "training/checkpoints/codec_v2/latest.pt",
                "train_args": {"scenes": 32, "renders": 400}, "operating_points": points}
    (models / "manifest.json").write_text(json.dumps(manifest))
    v2 = [_eval(models / "eval_unseen_240x320", SIZES[0], "v2", _bd(-2.4, -33.3, -17.7)),
          _eval(models / "eval_unseen_150x210", SIZES[1], "v2", _bd(+3.1, -28.8, -12.6))]
    v1 = [_eval(tmp_path / "v1" / "a", SIZES[0], "v1", _bd(+61.2, -11.1, +4.4), 0.05),
          _eval(tmp_path / "v1" / "b", SIZES[1], "v1", _bd(+70.5, -9.9, +8.8), 0.05)]
    grasp = {"codec": "v2", "detector": "models/detector", "command": "python3 -m training.codec."
             "grasp_accuracy --models models/codec_v2 (fixture)",
             "points": [{"index": 0, "delta": 1.59, "model_id": "0" * 16},
                        {"index": 1, "delta": 4.0, "model_id": "1".zfill(16)}],
             "sets": {"synth_test_clutter": {"images": 100, "folder": "y", "rows": {
                 "original": _grasp_row(230400, 99.0, 99.0), "point0": _grasp_row(4000, 9.0, 9.0),
                 "jpeg@point0": _grasp_row(4000, 9.0, 9.0), "point1": _grasp_row(1900, 9.0, 9.0),
                 "jpeg@point1": _grasp_row(1900, 9.0, 9.0)}},
                      "rendered_test_clutter": {"images": 100, "folder": "x", "rows": {
                 "original": _grasp_row(230400, 95.0, 90.3),
                 "point0": _grasp_row(4000, 96.0, 91.0), "jpeg@point0": _grasp_row(4010, 94.0, 89.0),
                 "point1": _grasp_row(1900, 92.0, 89.6), "jpeg@point1": _grasp_row(1910, 80.0, 70.0, 3)}}}}
    (models / "grasp_accuracy").mkdir()
    (models / "grasp_accuracy" / "results.json").write_text(json.dumps(grasp))
    return {"models": str(models), "v2": v2, "v1": v1, "grasp": str(models / "grasp_accuracy"),
            "tmp": tmp_path}


def _render(i, **over):
    args = {"models_dir": i["models"], "v2_evals": i["v2"], "v1_evals": i["v1"],
            "grasp_folder": i["grasp"]} | over
    return model_card.render_v2(**args)


def _line(card, *starts):
    hits = [ln for ln in card.splitlines() if all(s in ln for s in starts)]
    assert len(hits) == 1, (starts, hits)
    return hits[0]


def test_card_picks_up_the_measured_numbers(inputs):
    card = _render(inputs)
    # BD-rates side by side, v2 then v1, per metric: PSNR, MS-SSIM (RGB), MS-SSIM (Y').
    sections = card.split("### ")
    s320 = next(s for s in sections if s.startswith("320×240"))
    s210 = next(s for s in sections if s.startswith("210×150"))
    assert [ln for ln in s320.splitlines() if ln.startswith("| webp |")] == [
        "| webp | -2.4 % | +61.2 % | -5.0 % | -5.0 % | -33.3 % | -11.1 % |"]
    assert [ln for ln in s210.splitlines() if ln.startswith("| avif |")] == [
        "| avif | -5.0 % | -5.0 % | -5.0 % | -5.0 % | -12.6 % | +8.8 % |"]
    assert "| jpeg2000 | -5.0 % | -5.0 % | n/a | n/a | -5.0 % | -5.0 % |" in s320.splitlines()
    # Equal-bytes rows of both codecs, with the luma column.
    assert "| v2 0 | 1.59 | 3936 | 0.410 | **v2** | 31.25 | 0.9712 | 0.9801 | — |" in s320
    assert "| v1 0 | 1.59 | 4416 | 0.460 | **v1** | 31.30 | 0.9712 | 0.9801 | — |" in s320
    assert "NO (closest size)" in s320
    # Targets: met and missed both shown, per size.
    assert _line(card, "MS-SSIM (Y') BD-rate vs avif", "| 320×240 |").endswith("| -17.7 % | yes |")
    assert _line(card, "MS-SSIM (Y') BD-rate vs avif", "| 210×150 |").endswith("| -12.6 % | **no** |")
    assert _line(card, "MS-SSIM (Y') BD-rate vs webp", "| 320×240 |").endswith("| yes |")
    assert _line(card, "MS-SSIM (Y') BD-rate vs webp", "| 210×150 |").endswith("| **no** |")
    assert _line(card, "PSNR BD-rate vs webp", "| 320×240 |").endswith("| -2.4 % | yes |")
    assert _line(card, "PSNR BD-rate vs webp", "| 210×150 |").endswith("| +3.1 % | **no** |")
    # Grasp target: point1 is the only point at ≤ 1 % of raw (0.825 %); per object 89.6 vs 90.3
    # is within a point, image-wise 92 vs 95 is not.
    assert "rendered_test_clutter" in _line(card, "grasp accuracy (per object")
    assert _line(card, "grasp accuracy (per object").endswith(
        "point1 at 0.825 % of raw: 89.6 % vs original 90.3 % | yes |")
    assert _line(card, "grasp accuracy (image-wise").endswith(
        "point1 at 0.825 % of raw: 92.0 % vs original 95.0 % | **no** |")
    assert "| codec v2 point 1 (Δ 4.0) | 1900 |" in card
    assert "### rendered_test_clutter (100 held-out images)" in card
    # Manifest: measured bundle sizes, MACs, data sources and the commands.
    assert "| 0 | 1.59 | `0000000000000000` | `codec_0.egc` | 200 |" in card
    assert "| 1 | 4.0 | `0000000000000001` | `codec_1.egc` | 400 |" in card
    assert "| `edge_macs_320x240` | 412,345,678 |" in card
    assert photos.UNSEEN_SOURCE in card and "ukui-wallpapers" in card and "calla.png" in card
    assert "Bridge_by_Sander_Klootwijk.jpg" in card and "at most 400" in card
    assert "(fixture v2)" in card and "(fixture v1)" in card and "grasp_accuracy --models" in card
    assert "log-rate by PCHIP (fixture)" in card


def test_main_writes_the_v2_card(inputs):
    log = inputs["tmp"] / "train_log.csv"
    log.write_text("wall_s,step,bpp_y,bpp_z,ms_ssim,loss\n" + "".join(
        f"{10 * i},{50 * i},{1 - i / 100:.5f},0.06,0.9,1.5\n" for i in range(1, 31)))
    argv = ["--models", inputs["models"], "--grasp", inputs["grasp"], "--log", str(log)]
    for f in inputs["v2"]:
        argv += ["--eval", f]
    for f in inputs["v1"]:
        argv += ["--v1-eval", f]
    assert model_card.main(argv) == 0
    card = open(inputs["models"] + "/MODEL_CARD.md").read()
    assert card.startswith("# Learned codec v2")
    assert "Last logged step 1500 after 5.0 min." in card
    assert "| 5.0 | 1500 | 0.700 |" in card and "| 0.2 | 50 | 0.990 |" in card


def test_missing_or_mismatched_inputs_are_refused(inputs):
    with pytest.raises(CardInputError, match="--v1-eval: no evaluation at 150x210"):
        _render(inputs, v1_evals=inputs["v1"][:1])
    with pytest.raises(CardInputError, match="--grasp"):
        _render(inputs, grasp_folder=None)
    with pytest.raises(CardInputError, match=r"--eval \(v2\).*codec is 'v1'"):
        _render(inputs, v2_evals=inputs["v1"])
    with pytest.raises(CardInputError, match="two folders at size"):
        _render(inputs, v2_evals=[inputs["v2"][0], inputs["v2"][0]])

    def edit(path, fn):
        d = json.load(open(path))
        fn(d)
        json.dump(d, open(path, "w"))

    res = inputs["v2"][1] + "/results.json"
    orig = open(res).read()
    edit(res, lambda d: d.update(source="held-out test photos (photos.TEST)"))
    with pytest.raises(CardInputError, match="source"):
        _render(inputs)
    open(res, "w").write(orig)
    edit(res, lambda d: d["bd_rate_percent"].pop("ms_ssim_luma_vs_avif"))
    with pytest.raises(CardInputError, match="ms_ssim_luma_vs_'avif'"):
        _render(inputs)
    open(res, "w").write(orig)
    edit(res, lambda d: d.update(images=d["images"][:5]))
    with pytest.raises(CardInputError, match="whole unseen set"):
        _render(inputs)
    open(res, "w").write(orig)

    manifest = inputs["models"] + "/manifest.json"
    orig = open(manifest).read()
    bundle = inputs["models"] + "/codec_1.egc"
    good = open(bundle, "rb").read()
    open(bundle, "ab").write(b"x")
    with pytest.raises(CardInputError, match="point 1 bundle_sha256"):
        _render(inputs)
    open(bundle, "wb").write(good)
    edit(manifest, lambda d: d.pop("edge_macs_320x240"))
    with pytest.raises(CardInputError, match="MAC"):
        _render(inputs)
    open(manifest, "w").write(orig)
    edit(manifest, lambda d: d.update(codec="v1"))
    with pytest.raises(CardInputError, match="codec"):
        _render(inputs)
    open(manifest, "w").write(orig)

    edit(inputs["grasp"] + "/results.json", lambda d: d["sets"].pop("rendered_test_clutter"))
    with pytest.raises(CardInputError, match="rendered clutter set"):
        _render(inputs)


def test_card_without_v1_shows_v2_alone_and_says_so(inputs):
    card = _render(inputs, v1_evals=[])
    s320 = next(s for s in card.split("### ") if s.startswith("320×240"))
    # One column per metric (v2 only), and no v1 row.
    assert [ln for ln in s320.splitlines() if ln.startswith("| webp |")] == [
        "| webp | -2.4 % | -5.0 % | -33.3 % |"]
    assert "**v1**" not in s320 and "v1 was not evaluated on these photos" in card
