"""Camera effects applied to the rendered 640 x 480 frame: optical blur, 2 x 2 area downsampling
to 320 x 240, then sensor noise (read noise plus a shot-noise term that grows with brightness),
quantised to 8 bits. Exposure is applied by Blender's film (linear light) before this."""
from __future__ import annotations

import cv2
import numpy as np

_SHOT_GAIN = 0.02  # noise variance in levels^2 per level of signal: sigma 2.3 at 255


def apply(bgr: np.ndarray, blur_sigma_px: float, noise_sigma: float, out_size: tuple[int, int],
          rng: np.random.Generator) -> np.ndarray:
    """bgr uint8 [H, W, 3] at the sensor size -> uint8 [out_h, out_w, 3]."""
    img = bgr.astype(np.float32)
    if blur_sigma_px > 0:
        img = cv2.GaussianBlur(img, (0, 0), blur_sigma_px)
    if (img.shape[1], img.shape[0]) != tuple(out_size):
        img = cv2.resize(img, out_size, interpolation=cv2.INTER_AREA)
    sigma = np.sqrt(noise_sigma ** 2 + _SHOT_GAIN * img)
    img = img + sigma * rng.standard_normal(img.shape, dtype=np.float32)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8)
