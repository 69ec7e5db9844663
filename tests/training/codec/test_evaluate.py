"""The evaluation tool: BD-rate arithmetic, byte-budget search, and a tiny end-to-end run."""

import json
import os

import numpy as np
import pytest

from conftest import ROOT
from training.codec import baselines, evaluate, photos


def test_bd_rate_of_known_curves():
    r = np.array([0.08, 0.15, 0.3, 0.6])
    m = np.array([24.0, 27.0, 30.0, 33.0])
    assert abs(evaluate.bd_rate(r, m, r, m)) < 1e-9
    # The 0.1–0.5 bpp window ends are interpolated linearly, the curves by pchip: ±0.5 points.
    assert abs(evaluate.bd_rate(r / 2, m, r, m) - (-50.0)) < 0.5
    assert abs(evaluate.bd_rate(r * 1.25, m, r, m) - 25.0) < 0.5
    assert evaluate.bd_rate(r, m, r, m + 100) is None  # no overlap in quality


def test_budget_search_lands_within_five_percent():
    rng = np.random.default_rng(0)
    y, x = np.mgrid[0:96, 0:128]
    rgb = np.stack([(x * 2) % 256, (y * 3) % 256, (x + y) % 256], -1).astype(np.uint8)
    rgb = np.clip(rgb.astype(int) + rng.integers(-20, 20, rgb.shape), 0, 255).astype(np.uint8)
    for codec in baselines.CODECS:
        ref, _ = baselines.CODECS[codec][0](rgb, baselines.CODECS[codec][2] // 2)[0], None
        coded, ok = baselines.at_budget(codec, rgb, ref)
        assert ok and abs(coded.data_bytes - ref) <= 0.05 * ref, codec
        assert coded.decoded.shape == rgb.shape


@pytest.mark.skipif(not os.path.exists(os.path.join(ROOT, "models/codec/manifest.json")),
                    reason="no exported codec in models/codec")
def test_tiny_run_writes_table_plot_and_bd(tmp_path):
    assert evaluate.main(["--tiny", "--models", os.path.join(ROOT, "models/codec"),
                          "--out", str(tmp_path), "--threads", "1"]) == 0
    res = json.loads((tmp_path / "results.json").read_text())
    assert [p["index"] for p in res["operating_points"]] == [0, 1]
    for p in res["operating_points"]:
        assert p["mean"]["bytes"] > 0 and 0 < p["mean"]["ms_ssim"] <= 1
        assert set(p["baselines_at_equal_bytes"]) == set(baselines.CODECS)
    assert set(res["baseline_curves"]) == set(baselines.CODECS)
    assert set(res["bd_rate_percent"]) == {f"{m}_vs_{c}" for m in evaluate.BD_METRICS
                                           for c in baselines.CODECS}
    assert res["codec"] == "v1" and res["fit"] == "stretch"
    for p in res["operating_points"]:
        assert 0 < p["mean"]["ms_ssim_luma"] <= 1
        for b in p["baselines_at_equal_bytes"].values():
            assert 0 < b["ms_ssim_luma"] <= 1
    assert (tmp_path / "rd.png").stat().st_size > 1000
    table = (tmp_path / "table.md").read_text()
    assert "paper's layout" in table and "PCHIP" in table and "MS-SSIM (Y')" in table


def _disc(h, w):
    """A white disc of radius 0.4·min(h, w) on black, centred."""
    y, x = np.mgrid[0:h, 0:w]
    r = 0.4 * min(h, w)
    disc = ((y - (h - 1) / 2) ** 2 + (x - (w - 1) / 2) ** 2 <= r * r).astype(np.uint8) * 255
    return np.repeat(disc[..., None], 3, axis=2)


def test_crop_fit_keeps_the_aspect_and_centre():
    src = _disc(1080, 1920)  # a 16:9 wallpaper-like frame
    for size in ((240, 320), (150, 210)):
        out = evaluate.fit_image(src, size, "crop")
        assert out.shape == size + (3,) and out.flags["C_CONTIGUOUS"]
        # The disc stays round: its extent is the same across and down (±1 px of resampling).
        mask = out[..., 0] > 127
        rows, cols = np.nonzero(mask.any(1))[0], np.nonzero(mask.any(0))[0]
        height, width = rows[-1] - rows[0] + 1, cols[-1] - cols[0] + 1
        assert abs(height - width) <= 2, (size, height, width)
        assert abs((rows[0] + rows[-1]) / 2 - (size[0] - 1) / 2) <= 1
        assert abs((cols[0] + cols[-1]) / 2 - (size[1] - 1) / 2) <= 1
        # Stretching the same frame squashes the disc: the rule differs and the test can tell.
        squashed = evaluate.fit_image(src, size, "stretch")[..., 0] > 127
        rows = np.nonzero(squashed.any(1))[0]
        cols = np.nonzero(squashed.any(0))[0]
        assert abs((rows[-1] - rows[0]) - (cols[-1] - cols[0])) > 10
    # Smaller than the target: scaled up, then cropped.
    assert evaluate.fit_image(_disc(100, 100), (150, 210), "crop").shape == (150, 210, 3)
    with pytest.raises(ValueError, match="fit"):
        evaluate.fit_image(src, (240, 320), "pad")
    with pytest.raises(ValueError, match="size"):
        evaluate.fit_image(src, (0, 320), "crop")


def test_unseen_images_load_cropped_by_default():
    images = evaluate.load_images("unseen", (150, 210), 2)
    assert [n for n, _ in images] == [n for _, n in photos.UNSEEN[:2]]
    for (_, im), (folder, name) in zip(images, photos.UNSEEN[:2]):
        full = photos.load_rgb(os.path.join(folder, name))
        np.testing.assert_array_equal(im, evaluate.fit_image(full, (150, 210), "crop"))


def test_manifest_codec_version_and_missing_fields_are_refused(tmp_path):
    assert evaluate.codec_version({}) == "v1"
    assert evaluate.codec_version({"codec": "v2"}) == "v2"
    with pytest.raises(ValueError, match="codec"):
        evaluate.codec_version({"codec": "v3"})
    (tmp_path / "decoder_0.pt").write_bytes(b"")
    with pytest.raises(ValueError, match="decoder_torchscript"):
        evaluate._point_file(str(tmp_path), {"index": 0}, "decoder_torchscript")
    with pytest.raises(FileNotFoundError, match="bundle"):
        evaluate._point_file(str(tmp_path), {"index": 0, "bundle": "codec_0.egc"}, "bundle")


V2_MODELS = os.path.join(ROOT, "models/codec_v2")


def _v2_available():
    try:
        from training.codec import bundle, pipeline_v2  # noqa: F401
    except ImportError:
        return False
    return os.path.exists(os.path.join(V2_MODELS, "manifest.json"))


@pytest.mark.skipif(not _v2_available(), reason="pipeline_v2/bundle or models/codec_v2 not there yet")
def test_tiny_run_of_v2_bundles(tmp_path):
    assert evaluate.main(["--tiny", "--models", V2_MODELS, "--images", "unseen",
                          "--out", str(tmp_path), "--threads", "1"]) == 0
    res = json.loads((tmp_path / "results.json").read_text())
    assert res["codec"] == "v2" and res["fit"] == "crop" and res["source"] == photos.UNSEEN_SOURCE
    from training.codec import bundle, pipeline_v2

    manifest = json.loads(open(os.path.join(V2_MODELS, "manifest.json")).read())
    p = manifest["operating_points"][0]
    b = bundle.read_bundle(open(os.path.join(V2_MODELS, p["bundle"]), "rb").read())
    name, rgb = evaluate.load_images("unseen", (96, 128), 1)[0]
    data, _ = pipeline_v2.encode(b, rgb)
    row = res["operating_points"][0]["images"][0]
    assert row["image"] == name and row["bytes"] == len(data)  # the whole v2 FRAME data
    assert "**ours v2**" in (tmp_path / "table.md").read_text()
