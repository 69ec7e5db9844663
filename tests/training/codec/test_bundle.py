"""The v2 codec bundle (FORMAT.md section 5): round trip, the id, and every refusal."""
import hashlib
import os
import struct

import numpy as np
import pytest
import torch

from conftest import CODEC_V2, golden_v2_bundle
from training.codec import bundle as B
from training.codec import hyperprior as H
from training.codec.int8_export import hyper_decoder_to_model, hyper_encoder_to_model
from training.codec.entropy_tables import freqs_from_counts
from training.codec.model_file import EntropyTable, read_model, write_model
from training.common.crc32c import crc32c

DATA = CODEC_V2


@pytest.fixture(scope="module")
def bundle():
    return golden_v2_bundle()


@pytest.fixture(scope="module")
def data(bundle):
    return B.write_bundle(bundle)


def _parts(b: B.Bundle) -> list[bytes]:
    return [write_model(b.encoder), write_model(b.hyper_encoder), write_model(b.hyper_decoder)]


def _reseal(d: bytes | bytearray) -> bytes:
    """Recompute model_id and crc32c, so only the field a test changed is wrong."""
    d = bytearray(d)
    d[24:32] = hashlib.sha256(bytes(d[32:])).digest()[:8]
    d[20:24] = struct.pack("<I", crc32c(bytes(d[24:])))
    return bytes(d)


def _refused(d: bytes, field: str):
    with pytest.raises(B.BundleFormatError) as e:
        B.read_bundle(d)
    assert str(e.value).startswith(field), str(e.value)
    return e


def test_round_trip(bundle, data):
    back = B.read_bundle(data)
    assert _parts(back) == _parts(bundle)
    assert B.tables_bytes(back.scale_tables) == B.tables_bytes(H.scale_tables())
    assert B.write_bundle(back) == data
    assert back.latent_channels == 64 and back.downsample == 8
    assert back.delta == bundle.encoder.delta
    # The layout: header, then the three files and the tables back to back.
    sizes = struct.unpack_from("<5I", data, 32)
    parts = _parts(bundle)
    assert sizes[:3] == tuple(map(len, parts)) and sizes[3] == 64
    assert data[:8] == b"EGCODEC\x00" and struct.unpack_from("<3I", data, 8) == (1, 64, len(data))
    assert data[64:64 + sum(sizes[:3])] == b"".join(parts)
    assert data[64 + sum(sizes[:3]):] == B.tables_bytes(bundle.scale_tables)
    assert sizes[4] == len(data) - 64 - sum(sizes[:3])
    assert data[52:64] == bytes(12)


def test_id_is_the_sha256_prefix(bundle, data):
    want = hashlib.sha256(data[32:]).digest()[:8]
    assert B.bundle_id(data) == want == data[24:32] == bundle.model_id
    assert B.read_bundle(data).model_id == want
    # Any change of the contents changes the id.
    other = B.Bundle(bundle.encoder, bundle.hyper_encoder, bundle.hyper_decoder,
                     bundle.scale_tables[:-1] + [bundle.scale_tables[0]])
    assert B.bundle_id(B.write_bundle(other)) != want


def test_crc_is_crc32c_over_the_rest(data):
    assert struct.unpack_from("<I", data, 20)[0] == crc32c(data[24:])


def test_header_refusals(data):
    _refused(data[:40], "header")
    _refused(b"EGMODEL\x00" + data[8:], "magic")
    _refused(_reseal(data[:8] + struct.pack("<I", 2) + data[12:]), "bundle_version")
    _refused(_reseal(data[:12] + struct.pack("<I", 48) + data[16:]), "header_size")
    _refused(data[:-4], "total_size")
    _refused(data + bytes(4), "total_size")
    odd = _reseal(data[:16] + struct.pack("<I", len(data) + 2) + data[20:] + bytes(2))
    _refused(odd, "total_size")
    flipped = bytearray(data)
    flipped[5000] ^= 1
    _refused(bytes(flipped), "crc32c")
    wrong_id = bytearray(data)
    wrong_id[24] ^= 1
    wrong_id[20:24] = struct.pack("<I", crc32c(bytes(wrong_id[24:])))
    _refused(bytes(wrong_id), "model_id")
    for off in (52, 63):
        d = bytearray(data)
        d[off] = 1
        _refused(_reseal(d), "reserved")


def test_sizes_must_add_up(bundle, data):
    enc, ha, hs = (len(p) for p in _parts(bundle))
    # A size that breaks the sum.
    d = bytearray(data)
    d[32:36] = struct.pack("<I", enc + 4)
    _refused(_reseal(d), "encoder_size")
    d = bytearray(data)
    d[48:52] = struct.pack("<I", struct.unpack_from("<I", data, 48)[0] - 4)
    _refused(_reseal(d), "encoder_size")
    # Sizes that add up but cut the files in the wrong places: the embedded loader refuses.
    d = bytearray(data)
    d[32:40] = struct.pack("<II", enc + 4, ha - 4)
    _refused(_reseal(d), "encoder")
    d = bytearray(data)
    d[36:44] = struct.pack("<II", ha + 4, hs - 4)
    _refused(_reseal(d), "hyper_encoder")
    d = bytearray(data)
    d[32:36] = struct.pack("<I", enc + 2)
    d[36:40] = struct.pack("<I", ha - 2)
    _refused(_reseal(d), "encoder_size")  # not a multiple of 4


def test_embedded_file_refused(bundle, data):
    enc, ha, _ = (len(p) for p in _parts(bundle))
    for name, off in (("encoder", 64 + 1000), ("hyper_encoder", 64 + enc + 100),
                      ("hyper_decoder", 64 + enc + ha + 100)):
        d = bytearray(data)
        d[off] ^= 0x40  # inside the file, so its own CRC no longer matches
        e = _refused(_reseal(d), name)
        assert "crc32c" in str(e.value)


def test_channel_chain_and_file_kinds(bundle):
    enc, ha, hs = _parts(bundle)
    tables = B.tables_bytes(bundle.scale_tables)
    # h_s in place of h_a: its input has Z = 32 channels, not the encoder's C = 64.
    _refused(B.assemble([enc, hs, hs], tables, 64), "hyper_encoder")
    # h_a in place of h_s: its input has C = 64 channels, not h_a's Z = 32.
    _refused(B.assemble([enc, ha, ha], tables, 64), "hyper_decoder")
    # An h_s whose output has 16 channels, not C.
    torch.manual_seed(0)
    h_s = H.HyperDecoder(latent=16).train()
    with torch.no_grad():  # calibrate the activation ranges
        h_s(torch.randint(-3, 4, (1, 32, 2, 2)).float(), 8, 8)
    small = write_model(hyper_decoder_to_model(h_s.eval(), H.V_STEP))
    e = _refused(B.assemble([enc, ha, small], tables, 64), "hyper_decoder")
    assert "latent_channels" in str(e.value)
    # A 32 → 64 network with no D2S: the chain holds but it is not a hyper-decoder.
    h_a = H.HyperEncoder(latent=32, z=64).train()
    with torch.no_grad():
        h_a(torch.randint(-8, 9, (1, 32, 8, 8)).float())
    no_d2s = write_model(hyper_encoder_to_model(h_a.eval(), None))
    e = _refused(B.assemble([enc, ha, no_d2s], tables, 64), "hyper_decoder")
    assert "D2S" in str(e.value)
    # A version 2 file as the encoder, a version 1 file as a hyper network.
    _refused(B.assemble([ha, ha, hs], tables, 64), "encoder")
    _refused(B.assemble([enc, enc, hs], tables, 64), "hyper_encoder")
    with pytest.raises(B.BundleFormatError, match="hyper_encoder"):
        B.write_bundle(B.Bundle(bundle.encoder, bundle.hyper_decoder, bundle.hyper_decoder,
                                bundle.scale_tables))


def test_scale_levels_and_tables(bundle):
    parts = _parts(bundle)
    tables = bundle.scale_tables
    _refused(B.assemble(parts, B.tables_bytes(tables[:63]), 63), "scale_levels")
    _refused(B.assemble(parts, B.tables_bytes(tables + tables[:1]), 65), "scale_levels")
    # 64 levels announced, 63 records: the records run out.
    _refused(B.assemble(parts, B.tables_bytes(tables[:63]), 64), "scale_tables record 63")
    # 64 records plus 4 stray bytes.
    _refused(B.assemble(parts, B.tables_bytes(tables) + bytes(4), 64), "scale_tables")
    with pytest.raises(B.BundleFormatError, match="scale_levels"):
        B.write_bundle(B.Bundle(bundle.encoder, bundle.hyper_encoder, bundle.hyper_decoder,
                                tables[:10]))

    raw = B.tables_bytes(tables)
    offsets, pos = [], 0
    for t in tables:
        offsets.append(pos)
        pos += 8 + 2 * (t.n + 1) + (-(2 * (t.n + 1)) % 4)

    def bad(k: int, fn) -> bytes:
        r = bytearray(raw)
        fn(r, offsets[k])
        return B.assemble(parts, bytes(r), 64)

    def zero_freq(r, o):
        r[o + 8:o + 10] = b"\x00\x00"

    def sum_off(r, o):
        f = struct.unpack_from("<H", r, o + 8)[0]
        r[o + 8:o + 10] = struct.pack("<H", f + 1)

    def min_c(r, o):
        r[o:o + 4] = struct.pack("<i", -129)

    def n_c(r, o):
        r[o + 4:o + 8] = struct.pack("<I", 0)

    _refused(bad(3, zero_freq), "scale_tables record 3")
    _refused(bad(10, sum_off), "scale_tables record 10")
    _refused(bad(0, min_c), "scale_tables record 0")
    _refused(bad(63, n_c), "scale_tables record 63")
    # Laplace tables have an odd n_c (−R … R), so no padding; a record with n_c = 2 has some.
    padded = [EntropyTable(0, freqs_from_counts([5, 3, 1]))] + tables[1:]
    raw = B.tables_bytes(padded)
    assert len(B.read_bundle(B.assemble(parts, raw, 64)).scale_tables) == 64
    r = bytearray(raw)
    r[8 + 2 * 3] = 7
    e = _refused(B.assemble(parts, bytes(r), 64), "scale_tables record 0")
    assert "padding" in str(e.value)


def test_golden_files_are_what_the_bundle_embeds(bundle):
    # The hyper networks of the fixture are the golden files, unchanged by the round trip.
    for name, m in (("hyper_encoder.egm", bundle.hyper_encoder),
                    ("hyper_decoder.egm", bundle.hyper_decoder)):
        with open(os.path.join(DATA, name), "rb") as f:
            raw = f.read()
        assert write_model(m) == raw and read_model(raw).model_id == m.model_id
    assert np.array_equal(bundle.scale_tables[5].freqs, H.scale_tables()[5].freqs)
