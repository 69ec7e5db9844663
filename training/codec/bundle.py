"""Writer and reference reader of codec v2's bundle (`.egc`, FORMAT.md section 5).

One bundle is one operating point of codec v2: the edge encoder (a section 4 file, version 1), the
hyper-encoder h_a and the hyper-decoder h_s (section 4 files, version 2, int8 input) and the
SCALE_LEVELS scale tables the y stream is coded with (section 3 ENTR records). Layout (all
little-endian, every part 4-byte aligned, zero padding):

    0   u8[8]  magic "EGCODEC\\0"          32  u32 encoder_size
    8   u32    bundle_version 1           36  u32 hyper_encoder_size
    12  u32    header_size 64             40  u32 hyper_decoder_size
    16  u32    total_size                 44  u32 scale_levels (64)
    20  u32    crc32c over [24, total)    48  u32 scale_tables_size
    24  u8[8]  model_id = SHA-256([32, total))[:8]      52  u8[12] reserved (0)
    64  encoder file, h_a file, h_s file, then scale_levels ENTR records, ending at total_size.

`read_bundle` refuses every bundle section 5 refuses, raising BundleFormatError (a ValueError)
whose message names the field.
"""

from __future__ import annotations

import hashlib
import struct
from dataclasses import dataclass, field

import numpy as np

from ..common.crc32c import crc32c
from .model_file import (ACT_NONE, FORMAT_VERSION, FORMAT_VERSION_2, INPUT_INT8, INPUT_RGB,
                         MAX_TOTAL_SIZE, ConvOp, DepthToSpaceOp, EntropyTable, ModelFile,
                         ModelFormatError, read_model, write_model)

MAGIC = b"EGCODEC\x00"
BUNDLE_VERSION = 1
HEADER_SIZE = 64
SCALE_LEVELS = 64  # k = (v + 128) >> 2 of an int8 v takes exactly 64 values

_HEADER = struct.Struct("<8sIIII8sIIIII12s")
assert _HEADER.size == HEADER_SIZE


class BundleFormatError(ValueError):
    """A bundle that section 5 refuses; the message names the offending field."""


@dataclass
class Bundle:
    encoder: ModelFile
    hyper_encoder: ModelFile
    hyper_decoder: ModelFile
    scale_tables: list[EntropyTable]
    model_id: bytes = field(default=b"", compare=False)  # filled by read_bundle / write_bundle

    @property
    def latent_channels(self) -> int:
        return self.encoder.latent_channels

    @property
    def downsample(self) -> int:
        return self.encoder.downsample

    @property
    def delta(self) -> float:
        return self.encoder.delta


def _check(cond: bool, name: str, msg: str) -> None:
    if not cond:
        raise BundleFormatError(f"{name}: {msg}")


def tables_bytes(tables: list[EntropyTable]) -> bytes:
    """Consecutive ENTR records (FORMAT.md section 4: i32 min_c, u32 n_c, u16[n_c + 1], pad)."""
    out = bytearray()
    for t in tables:
        f = np.asarray(t.freqs, dtype="<u2").tobytes()
        out += struct.pack("<iI", t.min_value, t.n) + f + bytes(-len(f) % 4)
    return bytes(out)


def read_tables(data: bytes, count: int, where: str = "scale_tables") -> list[EntropyTable]:
    """`count` ENTR records filling `data` exactly; refuses an invalid record (section 3)."""
    pos, tables = 0, []
    for k in range(count):
        w = f"{where} record {k}"
        _check(pos + 8 <= len(data), w, "truncated")
        min_c, n_c = struct.unpack_from("<iI", data, pos)
        _check(-128 <= min_c <= 127, w, f"min_c {min_c} outside -128 … 127")
        _check(1 <= n_c <= 128 - min_c, w, f"n_c {n_c} outside 1 … {128 - min_c}")
        size = 2 * (n_c + 1)
        padded = size + (-size % 4)
        _check(pos + 8 + padded <= len(data), w, "truncated")
        freqs = np.frombuffer(data, dtype="<u2", count=n_c + 1, offset=pos + 8)
        _check(not any(data[pos + 8 + size:pos + 8 + padded]), w, "non-zero padding")
        _check(int(freqs.min()) >= 1, w, "a frequency is 0")
        _check(int(freqs.astype(np.int64).sum()) == 65536, w, "frequencies do not sum to 65536")
        tables.append(EntropyTable(min_c, freqs.astype(np.uint16)))
        pos += 8 + padded
    _check(pos == len(data), where, f"{len(data) - pos} bytes after the last record")
    return tables


def bundle_id(data: bytes) -> bytes:
    """The bundle's model id: the first 8 bytes of SHA-256 over bytes [32, total_size)."""
    return hashlib.sha256(bytes(data)[32:]).digest()[:8]


def _check_parts(enc: ModelFile, ha: ModelFile, hs: ModelFile, n_tables: int) -> None:
    """What section 5 asks of the three files beyond their own validity."""
    _check(enc.format_version == FORMAT_VERSION and enc.input_kind == INPUT_RGB, "encoder",
           "must be a format version 1 file with input_kind 0 (the RGB image)")
    for name, m in (("hyper_encoder", ha), ("hyper_decoder", hs)):
        _check(m.format_version == FORMAT_VERSION_2 and m.input_kind == INPUT_INT8, name,
               "must be a format version 2 file with input_kind 1 (an int8 tensor)")
    c = enc.latent_channels
    _check(ha.in_channels == c, "hyper_encoder",
           f"in_channels {ha.in_channels} != the encoder's latent_channels {c}")
    _check(hs.in_channels == ha.latent_channels, "hyper_decoder",
           f"in_channels {hs.in_channels} != the hyper-encoder's latent_channels "
           f"{ha.latent_channels}")
    _check(hs.latent_channels == c, "hyper_decoder",
           f"latent_channels {hs.latent_channels} != the encoder's latent_channels {c}")
    ops = hs.ops
    _check(len(ops) >= 3 and isinstance(ops[-1], ConvOp) and isinstance(ops[-2], DepthToSpaceOp)
           and isinstance(ops[-3], ConvOp) and ops[-1].in_tensor == ops[-2].out_tensor
           and ops[-2].in_tensor == ops[-3].out_tensor and ops[-1].activation == ACT_NONE,
           "hyper_decoder", "must end CONV → D2S → CONV (the last one's input is cropped)")
    _check(n_tables == SCALE_LEVELS, "scale_levels", f"{n_tables} != {SCALE_LEVELS}")


def assemble(parts: list[bytes], tables: bytes, scale_levels: int) -> bytes:
    """The bundle bytes around already serialised files and table records, header, CRC and id
    filled in; no check (write_bundle checks; tests use this to build bundles a reader refuses)."""
    total = HEADER_SIZE + sum(map(len, parts)) + len(tables)
    tail = struct.pack("<IIIII", *map(len, parts), scale_levels, len(tables)) + bytes(12)
    tail += b"".join(parts) + tables
    after_crc = hashlib.sha256(tail).digest()[:8] + tail
    return MAGIC + struct.pack("<IIII", BUNDLE_VERSION, HEADER_SIZE, total, crc32c(after_crc)) + \
        after_crc


def write_bundle(b: Bundle) -> bytes:
    """Serialise `b` (sets b.model_id and the three files' model ids); the bytes are read back."""
    _check_parts(b.encoder, b.hyper_encoder, b.hyper_decoder, len(b.scale_tables))
    parts = [write_model(b.encoder), write_model(b.hyper_encoder), write_model(b.hyper_decoder)]
    data = assemble(parts, tables_bytes(b.scale_tables), len(b.scale_tables))
    _check(len(data) <= MAX_TOTAL_SIZE, "total_size", f"{len(data)} bytes is over 16 MiB")
    read_bundle(data)
    b.model_id = bundle_id(data)
    return data


def read_bundle(data: bytes) -> Bundle:
    """Parse and validate a bundle; raises BundleFormatError naming the first bad field."""
    data = bytes(data)
    _check(len(data) >= HEADER_SIZE, "header", f"{len(data)} bytes is shorter than {HEADER_SIZE}")
    (magic, version, header_size, total, crc, model_id, enc_size, ha_size, hs_size, levels,
     tables_size, reserved) = _HEADER.unpack_from(data)
    _check(magic == MAGIC, "magic", f"{magic!r} is not {MAGIC!r}")
    _check(version == BUNDLE_VERSION, "bundle_version", f"{version} unsupported (expected 1)")
    _check(header_size == HEADER_SIZE, "header_size", f"{header_size} != {HEADER_SIZE}")
    _check(total == len(data), "total_size", f"{total} != file length {len(data)}")
    _check(total % 4 == 0 and total <= MAX_TOTAL_SIZE, "total_size",
           f"{total} is not a multiple of 4 of at most 16 MiB")
    _check(crc32c(data[24:]) == crc, "crc32c", "mismatch (corrupted bundle)")
    _check(bundle_id(data) == model_id, "model_id", "is not SHA-256 of bytes [32, total_size)")
    _check(reserved == bytes(12), "reserved", "not 0")
    sizes = (("encoder_size", enc_size), ("hyper_encoder_size", ha_size),
             ("hyper_decoder_size", hs_size), ("scale_tables_size", tables_size))
    for name, size in sizes:
        _check(size % 4 == 0 and size > 0, name, f"{size} is not a positive multiple of 4")
    _check(HEADER_SIZE + enc_size + ha_size + hs_size + tables_size == total, "encoder_size",
           "the four sizes (encoder_size, hyper_encoder_size, hyper_decoder_size, "
           f"scale_tables_size) plus {HEADER_SIZE} do not add up to total_size {total}")
    _check(levels == SCALE_LEVELS, "scale_levels", f"{levels} != {SCALE_LEVELS}")
    models, pos = [], HEADER_SIZE
    for name, size in sizes[:3]:
        part = name[:-len("_size")]
        try:
            models.append(read_model(data[pos:pos + size]))
        except ModelFormatError as e:
            raise BundleFormatError(f"{part}: {e}") from e
        pos += size
    tables = read_tables(data[pos:], levels)
    enc, ha, hs = models
    _check_parts(enc, ha, hs, len(tables))
    return Bundle(enc, ha, hs, tables, model_id)
