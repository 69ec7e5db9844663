"""Codec v2's full path (FORMAT.md section 5): the stream layout, exact round trips, refusals."""
import json
import os
import struct

import numpy as np
import pytest
import torch

from conftest import CODEC_V2, golden_v2_bundle
from training.codec import int_reference, pipeline_v2
from training.codec import model as M
from training.codec.pipeline_v2 import StreamError


@pytest.fixture(scope="module")
def bundle():
    return golden_v2_bundle()


def _read(name: str) -> bytes:
    with open(os.path.join(CODEC_V2, name), "rb") as f:
        return f.read()


def _vectors():
    return json.loads(_read("vectors.json"))["vectors"]


def _rgb(v) -> np.ndarray:
    return np.frombuffer(_read(v["files"]["rgb"]["file"]), np.uint8).reshape(
        v["height"], v["width"], 3)


@pytest.fixture(scope="module")
def frame(bundle):
    """A 50×70 image (latent 7×9: h_s's 8×12 grid is cropped) and its v2 data."""
    rng = np.random.default_rng(5)
    base = np.kron(rng.integers(0, 256, (7, 9, 3)), np.ones((8, 8, 1)))[:50, :70]
    rgb = np.clip(base + rng.normal(0, 12, base.shape), 0, 255).astype(np.uint8)
    data, hw = pipeline_v2.encode(bundle, rgb)
    return rgb, data, hw


def test_streams_are_the_golden_ones(bundle):
    for v in _vectors():
        data, hw = pipeline_v2.encode(bundle, _rgb(v))
        z_stream = _read(v["files"]["z.rans"]["file"])
        y_stream = _read(v["files"]["y.rans"]["file"])
        assert list(hw) == v["y_shape_hwc"][:2]
        assert data[:4] == b"\x02\x00\x00\x00"
        assert struct.unpack_from("<I", data, 4)[0] == len(z_stream) == v["z_bytes"]
        assert data[8:8 + len(z_stream)] == z_stream
        assert data[8 + len(z_stream):] == y_stream


def test_round_trip_is_exact(bundle, frame):
    rgb, data, hw = frame
    y = int_reference.run_encoder(bundle.encoder, rgb)
    assert hw == (7, 9) and y.shape == (7, 9, 64)
    assert pipeline_v2.output_hw(bundle.hyper_encoder, 7, 9) == (2, 3)
    got = pipeline_v2.decode_symbols(bundle, data, hw)
    assert got.dtype == np.int8 and np.array_equal(got, y)
    assert np.abs(y).max() > 3  # a real signal
    for v in _vectors():
        data, hw = pipeline_v2.encode(bundle, _rgb(v))
        y = np.frombuffer(_read(v["files"]["y.i8"]["file"]), np.int8).reshape(v["y_shape_hwc"])
        assert np.array_equal(pipeline_v2.decode_symbols(bundle, data, hw), y)


def test_decode_through_a_decoder(bundle, frame):
    rgb, data, hw = frame
    torch.manual_seed(0)
    dec = M.Decoder().folded(bundle.delta).eval()
    out = pipeline_v2.decode(bundle, dec, data, hw, rgb.shape[:2])
    assert out.shape == rgb.shape and out.dtype == np.uint8
    y = pipeline_v2.decode_symbols(bundle, data, hw)
    with torch.no_grad():
        x = dec(torch.tensor(y, dtype=torch.float32).permute(2, 0, 1)[None])
    want = np.clip(np.round(x[0, :, :50, :70].permute(1, 2, 0).numpy() * 255), 0, 255)
    assert np.array_equal(out, want.astype(np.uint8))


def _refused(bundle, data, hw, field):
    with pytest.raises(StreamError) as e:
        pipeline_v2.decode_symbols(bundle, data, hw)
    assert str(e.value).startswith(field), str(e.value)


def test_header_refusals(bundle, frame):
    _, data, hw = frame
    z = struct.unpack_from("<I", data, 4)[0]
    for version in (0, 1, 3, 255):
        _refused(bundle, bytes([version]) + data[1:], hw, "stream_version")
    for i in (1, 2, 3):
        d = bytearray(data)
        d[i] = 1
        _refused(bundle, bytes(d), hw, "reserved")
    for bad in (z + 1, z - 1, 0, 2, len(data) - 10, len(data) - 8, 1 << 31):
        _refused(bundle, data[:4] + struct.pack("<I", bad) + data[8:], hw, "z_bytes")
    _refused(bundle, data[:7], hw, "data")
    _refused(bundle, data[:8 + z], hw, "z_bytes")  # no y stream at all
    _refused(bundle, data[:8 + z + 2], hw, "z_bytes")  # a y stream of 2 bytes
    _refused(bundle, data, (0, 9), "latent_hw")


def test_corrupt_streams_refused(bundle, frame):
    _, data, hw = frame
    z = struct.unpack_from("<I", data, 4)[0]
    # A flipped byte in either stream, a y stream one word short or long, the wrong latent size.
    for off in (8, 8 + z // 2, 8 + z - 1):
        d = bytearray(data)
        d[off] ^= 0x5A
        with pytest.raises(StreamError, match="^[zy] stream"):
            pipeline_v2.decode_symbols(bundle, bytes(d), hw)
    for off in (8 + z, 8 + z + 7, len(data) // 2 + 5, len(data) - 1):
        d = bytearray(data)
        d[off] ^= 0x5A
        _refused(bundle, bytes(d), hw, "y stream")
    _refused(bundle, data[:-2], hw, "y stream")
    _refused(bundle, data + b"\x00\x00", hw, "y stream")
    with pytest.raises(StreamError):
        pipeline_v2.decode_symbols(bundle, data, (7, 10))
