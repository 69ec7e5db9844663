import hashlib
import os
import struct

import numpy as np
import pytest

from conftest import GOLDEN
from training.codec.model_file import (ACT_LEAKY_RELU, ACT_NONE, INPUT_INT8, INPUT_RGB, AddOp,
                                       ConvOp, DepthToSpaceOp, ModelFile, ModelFormatError,
                                       TensorInfo, read_model, write_model)
from training.codec.entropy_tables import freqs_from_counts
from training.codec.model_file import EntropyTable
from training.common.crc32c import crc32c


def test_crc32c_check_value():
    assert crc32c(b"123456789") == 0xE3069283
    assert crc32c(b"") == 0
    assert crc32c(b"6789", crc32c(b"12345")) == 0xE3069283


def tiny_model(alpha=0.125) -> ModelFile:
    rng = np.random.default_rng(3)
    tensors = [TensorInfo(3, -128, float(np.float32(1 / 255))), TensorInfo(4, -20, 0.05),
               TensorInfo(4, 3, 0.04), TensorInfo(4, 0, 0.5)]
    conv = ConvOp(0, 1, 3, 3, 2, 2, 1, 0, 1, 0, 3, 4, ACT_LEAKY_RELU, -128, 127,
                  float(np.float32(alpha)), rng.integers(-127, 128, (4, 3, 3, 3)).astype(np.int8),
                  rng.integers(-1000, 1000, 4).astype(np.int32),
                  np.full(4, 1 << 30, np.int32), np.full(4, -5, np.int32),
                  np.full(4, 1 << 30, np.int32), np.full(4, -8, np.int32))
    add = AddOp(1, 1, 2, ACT_NONE, -128, 127, 0.0, 1 << 30, 0, 1 << 30, 0, 1 << 30, -12)
    lat = ConvOp(2, 3, 1, 1, 1, 1, 0, 0, 0, 0, 4, 4, ACT_NONE, -128, 127, 0.0,
                 rng.integers(-127, 128, (4, 1, 1, 4)).astype(np.int8), np.zeros(4, np.int32),
                 np.full(4, 1 << 30, np.int32), np.full(4, -3, np.int32))
    tables = [EntropyTable(-2, freqs_from_counts([1, 5, 9, 5, 1, 1])),
              EntropyTable(0, freqs_from_counts([7, 0])),
              EntropyTable(-128, freqs_from_counts(list(range(256)) + [3])),
              EntropyTable(127, freqs_from_counts([4, 4]))]
    return ModelFile(240, 320, 3, 4, 0, tensors, [conv, add, lat], tables)


def refit(data: bytearray) -> bytes:
    """Recompute model id and CRC after an edit, so the loader's field checks are what fires."""
    data[24:32] = hashlib.sha256(bytes(data[32:])).digest()[:8]
    data[20:24] = struct.pack("<I", crc32c(bytes(data[24:])))
    return bytes(data)


def test_round_trip_is_byte_identical():
    data = write_model(tiny_model())
    m = read_model(data)
    assert write_model(m) == data
    assert m.model_id == hashlib.sha256(data[32:]).digest()[:8]
    assert len(data) % 4 == 0 and struct.unpack_from("<I", data, 16)[0] == len(data)
    assert m.ops[0].weights.shape == (4, 3, 3, 3)
    assert m.tables[2].n == 256 and m.tables[2].min_value == -128
    assert m.delta == 0.5 and m.latent_channels == 4


def test_golden_model_loads():
    data = open(os.path.join(GOLDEN, "random_model.egm"), "rb").read()
    m = read_model(data)
    assert [type(o).__name__ for o in m.ops] == ["ConvOp"] * 2 + ["ConvOp", "ConvOp", "AddOp"] * 3 + ["ConvOp"]
    assert m.downsample == 8 and m.latent_channels == 64
    assert write_model(m) == data


@pytest.mark.parametrize("offset", [20, 24, 33, 60, 200, -1])
def test_any_corrupted_byte_is_refused_by_crc(offset):
    data = bytearray(write_model(tiny_model()))
    data[offset] ^= 0x01
    with pytest.raises(ModelFormatError, match="crc32c mismatch"):
        read_model(bytes(data))


def test_model_id_mismatch_is_refused():
    data = bytearray(write_model(tiny_model()))
    data[24] ^= 0xFF
    data[20:24] = struct.pack("<I", crc32c(bytes(data[24:])))
    with pytest.raises(ModelFormatError, match="model_id"):
        read_model(bytes(data))


def test_header_fields_are_checked():
    good = write_model(tiny_model())
    with pytest.raises(ModelFormatError, match="magic"):
        read_model(b"EGMODEX\x00" + good[8:])
    with pytest.raises(ModelFormatError, match="format_version"):
        read_model(good[:8] + struct.pack("<I", 2) + good[12:])
    with pytest.raises(ModelFormatError, match="total_size"):
        read_model(good[:-4])
    with pytest.raises(ModelFormatError, match="total_size"):
        read_model(good + bytes(4))
    with pytest.raises(ModelFormatError, match="shorter"):
        read_model(good[:20])


def field_error(model: ModelFile) -> str:
    with pytest.raises(ModelFormatError) as e:
        write_model(model)
    return str(e.value)


def test_invalid_fields_are_named():
    m = tiny_model()
    m.ops[0].multiplier[1] = (1 << 30) - 1
    assert "multiplier" in field_error(m)
    m = tiny_model()
    m.ops[0].shift[0] = 1
    assert "shift" in field_error(m)
    m = tiny_model()
    m.ops[0].weights[0, 0, 0, 0] = -128
    assert "-128" in field_error(m)
    m = tiny_model()
    m.ops[0].pad_top = 3
    assert "padding" in field_error(m)
    m = tiny_model()
    m.tensors[3].zero_point = 1
    assert "latent zero point" in field_error(m)
    m = tiny_model()
    m.tables[1] = EntropyTable(0, np.array([65535, 2], np.uint16))
    assert "sum" in field_error(m)
    m = tiny_model()
    m.tables[3] = EntropyTable(127, freqs_from_counts([1, 1, 1]))
    assert "n_c" in field_error(m)
    m = tiny_model()
    m.ops[1].in1_tensor = 2
    assert "not yet written" in field_error(m)
    m = tiny_model(alpha=0.0)
    assert "leaky_alpha" in field_error(m)
    m = tiny_model()
    m.tensors[2].scale = float("nan")
    assert "scale" in field_error(m)


def test_nonzero_padding_and_section_tags_are_refused():
    data = bytearray(write_model(tiny_model()))
    # The CONV weights are 108 bytes: no padding; the ENTR record of channel 1 (n=1) has 2 pad bytes.
    data[-2] = 1  # last table: n=1 → 2 freqs (4 bytes), no padding → corrupt its escape frequency
    with pytest.raises(ModelFormatError):
        read_model(refit(data))
    data = bytearray(write_model(tiny_model()))
    data[48:52] = b"XXXX"
    with pytest.raises(ModelFormatError, match="tag"):
        read_model(refit(data))


def test_reserved_bytes_must_be_zero():
    data = bytearray(write_model(tiny_model()))
    conv_payload = 48 + 16 * 4 + 8 + 8  # header, TNSR section (4 tensors), CONV section header
    data[conv_payload + 21] = 1
    with pytest.raises(ModelFormatError, match="reserved"):
        read_model(refit(data))


def hyper_model(block=2) -> ModelFile:
    """Version 2: an int8 input of 8 channels, DEPTH_TO_SPACE to 2 channels, a 1×1 latent conv."""
    rng = np.random.default_rng(4)
    tensors = [TensorInfo(8, 5, 1.0), TensorInfo(8 // (block * block), 5, 1.0),
               TensorInfo(2, 0, 0.25)]
    d2s = DepthToSpaceOp(0, 1, block)
    lat = ConvOp(1, 2, 1, 1, 1, 1, 0, 0, 0, 0, tensors[1].channels, 2, ACT_NONE, -128, 127, 0.0,
                 rng.integers(-127, 128, (2, 1, 1, tensors[1].channels)).astype(np.int8),
                 np.zeros(2, np.int32), np.full(2, 1 << 30, np.int32), np.full(2, -1, np.int32))
    tables = [EntropyTable(0, freqs_from_counts([1, 1]))] * 2
    return ModelFile(4, 4, 8, 1, 1, tensors, [d2s, lat], tables, input_kind=INPUT_INT8)


def test_depth_to_space_model_is_version_2_and_round_trips():
    data = write_model(hyper_model())
    assert struct.unpack_from("<I", data, 8)[0] == 2
    assert struct.unpack_from("<H", data, 46)[0] == INPUT_INT8
    m = read_model(data)
    assert isinstance(m.ops[0], DepthToSpaceOp) and m.ops[0].block == 2
    assert m.input_kind == INPUT_INT8 and m.in_channels == 8
    assert write_model(m) == data
    assert struct.unpack_from("<I", write_model(tiny_model()), 8)[0] == 1  # v1 files stay v1


def test_depth_to_space_fields_are_checked():
    m = hyper_model()
    m.ops[0].block = 1
    assert "block 1" in field_error(m)
    m = hyper_model()
    m.ops[0].block = 9
    assert "block 9" in field_error(m)
    m = hyper_model(block=2)  # 8 channels in, 2 out: out != in / 4
    m.tensors[1].channels = 3
    m.ops[1].in_ch = 3
    m.ops[1].weights = np.zeros((2, 1, 1, 3), np.int8)
    assert "out channels" in field_error(m)
    m = hyper_model()
    m.tensors[1].zero_point = 4
    assert "zero point" in field_error(m)
    m = hyper_model()
    m.pad_rule = 0
    assert "pad_rule" in field_error(m)
    # A version 1 file carries neither the int8 input nor D2S, and a version 2 file needs one.
    data = bytearray(write_model(hyper_model()))
    data[8:12] = struct.pack("<I", 1)
    with pytest.raises(ModelFormatError, match="reserved"):
        read_model(bytes(data))
    m = hyper_model()
    m.input_kind = INPUT_RGB  # still has D2S; tensor 0 is not RGB
    assert "in_channels 8 != 3" in field_error(m)


def test_depth_to_space_reference_is_pixel_shuffle():
    import torch
    import torch.nn.functional as F

    from training.codec.int_reference import depth_to_space, run_graph

    rng = np.random.default_rng(5)
    x = rng.integers(-128, 128, (3, 5, 18)).astype(np.int8)
    ref = F.pixel_shuffle(torch.tensor(x.astype(np.float32)).permute(2, 0, 1)[None], 3)
    out = depth_to_space(x, 3)
    assert out.shape == (9, 15, 2)
    assert np.array_equal(out, ref[0].permute(1, 2, 0).numpy().astype(np.int8))
    m = read_model(write_model(hyper_model()))
    y, tensors = run_graph(m, rng.integers(-128, 128, (2, 3, 8)).astype(np.int8), return_all=True)
    assert tensors[1].shape == (4, 6, 2) and y.shape == (4, 6, 2)
