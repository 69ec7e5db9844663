"""Codec v2's golden vectors (tests/data/codec_v2/): the generator reproduces every file, and the
files agree with the integer reference and the rANS coders step by step."""
import json
import os

import numpy as np

from conftest import ROOT
from training.codec import golden_v2, int_reference, pipeline_v2, rans
from training.codec.bundle import read_bundle, write_bundle
from training.codec.hyperprior import SCALE_LEVELS, scale_tables
from training.codec.model_file import DepthToSpaceOp, INPUT_INT8, read_model

DATA = os.path.join(ROOT, "tests", "data", "codec_v2")


def _read(name: str) -> bytes:
    with open(os.path.join(DATA, name), "rb") as f:
        return f.read()


def test_generator_reproduces_every_file(capsys):
    assert golden_v2.main(["--check"]) == 0, capsys.readouterr().out


def test_files_follow_the_integer_chain():
    manifest = json.loads(_read("vectors.json"))
    encoder = read_model(open(golden_v2.ENCODER, "rb").read())
    ha = read_model(_read("hyper_encoder.egm"))
    hs = read_model(_read("hyper_decoder.egm"))
    assert ha.input_kind == hs.input_kind == INPUT_INT8
    assert sum(isinstance(op, DepthToSpaceOp) for op in hs.ops) == 2
    assert (ha.model_id.hex(), hs.model_id.hex()) == (manifest["hyper_encoder_id"],
                                                       manifest["hyper_decoder_id"])
    tables = scale_tables()
    ks, escapes = set(), 0
    for v in manifest["vectors"]:
        f = {k: _read(e["file"]) for k, e in v["files"].items()}
        rgb = np.frombuffer(f["rgb"], np.uint8).reshape(v["height"], v["width"], 3)
        y = int_reference.run_encoder(encoder, rgb)
        assert y.tobytes() == f["y.i8"] and list(y.shape) == v["y_shape_hwc"]
        z, ha_t = int_reference.run_graph(ha, y, return_all=True)
        assert z.tobytes() == f["z.i8"]
        out, hs_t = int_reference.run_graph(hs, z, return_all=True, crop_last_input=y.shape[:2])
        assert out.tobytes() == f["v.i8"] and out.shape == y.shape
        k = ((out.astype(np.int32) + 128) >> 2).reshape(-1)
        assert k.astype(np.uint8).tobytes() == f["k.u8"]
        for t in v["intermediate"]:
            got = (ha_t if t["net"] == "ha" else hs_t)[t["tensor"]]
            assert got.tobytes() == _read(t["file"]) and list(got.shape) == t["shape_hwc"]
        assert rans.encode(z, ha.tables) == f["z.rans"]
        assert rans.encode_indexed(y.reshape(-1), k, tables) == f["y.rans"]
        assert np.array_equal(rans.decode_indexed(f["y.rans"], k, tables), y.reshape(-1))
        ks |= set(k.tolist())
        escapes += v["z_escapes"] + v["y_escapes"]
    assert len(ks) > SCALE_LEVELS // 2  # the indices cover most of the table
    cropped = [v for v in manifest["vectors"] if v["y_shape_hwc"][0] % 4 or v["y_shape_hwc"][1] % 4]
    assert cropped  # one latent makes h_s crop its grid before the last conv
    assert escapes > 0  # both coders' escapes are exercised


def test_bundle_and_frames_are_the_whole_path():
    manifest = json.loads(_read("vectors.json"))
    data = _read("bundle.egc")
    b = read_bundle(data)
    assert b.model_id.hex() == manifest["bundle"]["model_id"]
    assert (b.encoder.model_id.hex(), b.hyper_encoder.model_id.hex(),
            b.hyper_decoder.model_id.hex()) == (manifest["encoder_id"],
                                                manifest["hyper_encoder_id"],
                                                manifest["hyper_decoder_id"])
    with open(golden_v2.ENCODER, "rb") as f:
        encoder = f.read()
    parts = encoder + _read("hyper_encoder.egm") + _read("hyper_decoder.egm")
    assert data[64:64 + len(parts)] == parts
    tables = open(os.path.join(golden_v2.INDEXED_DIR, "tables.bin"), "rb").read()
    assert data[64 + len(parts):] == tables
    assert write_bundle(b) == data
    for v in manifest["vectors"]:
        frame = _read(v["files"]["frame.bin"]["file"])
        z, y = _read(v["files"]["z.rans"]["file"]), _read(v["files"]["y.rans"]["file"])
        assert frame == bytes([2, 0, 0, 0]) + len(z).to_bytes(4, "little") + z + y
        hw = tuple(v["y_shape_hwc"][:2])
        got = pipeline_v2.decode_symbols(b, frame, hw)
        assert got.tobytes() == _read(v["files"]["y.i8"]["file"])
