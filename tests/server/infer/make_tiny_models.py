"""Tiny graphs for the server's backend tests (not the shipped models): a decoder with the
FORMAT.md section 2 interface and a two-output "backbone", each as TorchScript and ONNX, plus
golden inputs and PyTorch's outputs.

    /usr/bin/python3 make_tiny_models.py OUT_DIR

Tensor files: u32 ndim, u32 dims[ndim], float32 data (all little-endian).
"""
import io
import os
import struct
import sys

import numpy as np
import torch
from torch import nn


class TinyDecoder(nn.Module):
    """latent symbols [N, 64, h, w] -> RGB [N, 3, 8h, 8w] in [0, 1]; multiplies by delta itself.
    64 channels and f = 8 like models/golden/random_model.egm, so golden latents decode."""

    def __init__(self, delta: float = 0.0423):
        super().__init__()
        self.delta = delta
        self.mix = nn.Conv2d(64, 16, 1)
        self.up = nn.Upsample(scale_factor=8, mode="nearest")
        self.out = nn.Conv2d(16, 3, 3, padding=1)

    def forward(self, q):
        x = torch.relu(self.mix(q * self.delta))
        return torch.sigmoid(self.out(self.up(x)))


class TinyBackbone(nn.Module):
    """image [N, 3, H, W] -> (features [N, 8, H/2, W/2], objectness [N, 1, H/2, W/2])."""

    def __init__(self):
        super().__init__()
        self.stem = nn.Conv2d(3, 8, 3, stride=2, padding=1)
        self.obj = nn.Conv2d(8, 1, 1)

    def forward(self, image):
        f = torch.relu(self.stem(image))
        return f, torch.sigmoid(self.obj(f))


def write_tensor(path, t):
    a = np.ascontiguousarray(t.detach().numpy().astype(np.float32))
    with open(path, "wb") as f:
        f.write(struct.pack("<I", a.ndim))
        f.write(struct.pack("<%dI" % a.ndim, *a.shape))
        f.write(a.astype("<f4").tobytes())


def export(module, example, base, input_names, output_names, dynamic):
    module.eval()
    torch.jit.trace(module, example).save(base + ".pt")
    buf = io.BytesIO()
    torch.onnx.export(module, example, buf, opset_version=11, input_names=input_names,
                      output_names=output_names, dynamic_axes=dynamic)
    with open(base + ".onnx", "wb") as f:
        f.write(buf.getvalue())


def main(out):
    os.makedirs(out, exist_ok=True)
    torch.manual_seed(7)
    dec, bb = TinyDecoder(), TinyBackbone()
    g = torch.Generator().manual_seed(11)
    q = torch.randint(-6, 7, (2, 64, 3, 5), generator=g).float()
    img = torch.rand(2, 3, 12, 20, generator=g)
    export(dec, q, os.path.join(out, "tiny_decoder"), ["latent"], ["rgb"],
           {"latent": {0: "n", 2: "h", 3: "w"}, "rgb": {0: "n", 2: "H", 3: "W"}})
    export(bb, img, os.path.join(out, "tiny_backbone"), ["image"], ["features", "objectness"],
           {"image": {0: "n", 2: "H", 3: "W"}})
    with torch.no_grad():
        write_tensor(os.path.join(out, "decoder_in.bin"), q)
        write_tensor(os.path.join(out, "decoder_out.bin"), dec(q))
        write_tensor(os.path.join(out, "backbone_in.bin"), img)
        f, o = bb(img)
        write_tensor(os.path.join(out, "backbone_out0.bin"), f)
        write_tensor(os.path.join(out, "backbone_out1.bin"), o)


if __name__ == "__main__":
    main(sys.argv[1])
