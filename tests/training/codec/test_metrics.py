"""Quality metrics: MS-SSIM on luma (BT.601 Y') next to PSNR, SSIM and MS-SSIM on RGB."""

import numpy as np
import pytest

from conftest import ROOT  # noqa: F401  (puts the repository on sys.path)
from training.codec import metrics


def _texture(h=240, w=320, seed=0):
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:h, 0:w]
    base = 128 + 40 * np.sin(x / 9.0)[..., None] * np.cos(y / 13.0)[..., None]
    rgb = base + rng.normal(0, 12, (h, w, 3))
    return np.clip(rgb, 40, 215).astype(np.uint8)


def test_luma_is_bt601():
    rgb = np.array([[[255, 0, 0], [0, 255, 0], [0, 0, 255], [10, 20, 30]]], np.uint8)
    np.testing.assert_allclose(metrics.luma(rgb)[0],
                               [0.299 * 255, 0.587 * 255, 0.114 * 255, 2.99 + 11.74 + 3.42])
    with pytest.raises(ValueError, match="rgb"):
        metrics.luma(rgb[..., :2])


def test_identical_images_score_one():
    rgb = _texture()
    q = metrics.quality_u8(rgb, rgb.copy())
    assert q["psnr"] == float("inf")
    assert abs(q["ms_ssim"] - 1) < 1e-12 and abs(q["ms_ssim_luma"] - 1) < 1e-12


def test_luma_ignores_a_chroma_only_change_that_rgb_sees():
    rgb = _texture()
    # A spatially random change along a luma-neutral colour direction (0.299a + 0.587b + 0.114c = 0).
    direction = np.array([20.0, -(0.299 * 20 + 0.114 * 20) / 0.587, 20.0])
    assert abs(direction @ np.array([0.299, 0.587, 0.114])) < 1e-12
    sign = np.random.default_rng(1).choice([-1.0, 1.0], rgb.shape[:2])
    test = np.clip(np.rint(rgb + sign[..., None] * direction), 0, 255).astype(np.uint8)
    q = metrics.quality_u8(rgb, test)
    assert q["ms_ssim_luma"] > 0.995  # only the rounding to uint8 reaches Y'
    assert q["ms_ssim"] < 0.95
    assert q["ms_ssim"] < q["ms_ssim_luma"] - 0.05


def test_luma_sees_a_luma_change():
    rgb = _texture()
    noise = np.random.default_rng(2).normal(0, 25, rgb.shape[:2])[..., None]
    test = np.clip(rgb + noise, 0, 255).astype(np.uint8)  # the same change in R, G and B
    q = metrics.quality_u8(rgb, test)
    assert q["ms_ssim_luma"] < 0.97


def test_grey_images_score_the_same_on_luma_and_rgb():
    grey = _texture()[..., :1].repeat(3, axis=2)
    test = np.clip(grey.astype(int) + np.random.default_rng(3).integers(-30, 30, grey.shape[:2])[..., None],
                   0, 255).astype(np.uint8)
    q = metrics.quality_u8(grey, test)
    assert q["ms_ssim"] < 0.99
    assert abs(q["ms_ssim"] - q["ms_ssim_luma"]) < 1e-9


def test_shape_mismatch_is_refused():
    with pytest.raises(ValueError, match="test"):
        metrics.quality_u8(_texture(), _texture(120, 160))
