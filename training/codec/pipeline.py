"""The full codec path as it runs in use: int8 encoder (integer reference) → rANS → float decoder."""

from __future__ import annotations

import numpy as np
import torch

from . import int_reference, rans
from .model_file import ModelFile


def encode(model: ModelFile, rgb: np.ndarray) -> tuple[bytes, tuple[int, int]]:
    """uint8 RGB → (bitstream, latent h×w) exactly as the edge firmware produces them."""
    latent = int_reference.run_encoder(model, rgb)
    return rans.encode(latent, model.tables), latent.shape[:2]


def decode(model: ModelFile, decoder, stream: bytes, latent_hw: tuple[int, int],
           out_hw: tuple[int, int]) -> np.ndarray:
    """Bitstream → uint8 RGB of out_hw, with a decoder taking FORMAT.md section 2's I/O."""
    return reconstruct(decoder, rans.decode(stream, latent_hw, model.tables), out_hw)


def reconstruct(decoder, latent: np.ndarray, out_hw: tuple[int, int]) -> np.ndarray:
    """int8 latent [h, w, C] → uint8 RGB of out_hw through a decoder of FORMAT.md section 2's I/O
    (float32 NCHW symbols in, RGB in [0, 1] out, cropped to out_hw)."""
    q = torch.tensor(latent, dtype=torch.float32).permute(2, 0, 1)[None].contiguous()
    with torch.no_grad():
        x = decoder(q)
    h, w = out_hw
    rgb = x[0, :, :h, :w].permute(1, 2, 0).numpy()
    return np.clip(np.round(rgb * 255.0), 0, 255).astype(np.uint8)
