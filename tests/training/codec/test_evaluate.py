"""The evaluation tool: BD-rate arithmetic, byte-budget search, and a tiny end-to-end run."""

import json
import os

import numpy as np
import pytest

from conftest import ROOT
from training.codec import baselines, evaluate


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
    assert "psnr_vs_jpeg" in res["bd_rate_percent"]
    assert (tmp_path / "rd.png").stat().st_size > 1000
    assert "paper's layout" in (tmp_path / "table.md").read_text()
