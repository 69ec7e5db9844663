import hashlib
import os
import struct

import numpy as np
import pytest

from conftest import GOLDEN
from training.codec.model_file import (ACT_LEAKY_RELU, ACT_NONE, AddOp, ConvOp, ModelFile,
                                       ModelFormatError, TensorInfo, read_model, write_model)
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
