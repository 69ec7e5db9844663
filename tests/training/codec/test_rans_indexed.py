"""Indexed rANS coding (codec v2's scale hyperprior): the 64 Laplace tables, encode/decode with a
table index per symbol, and the golden vectors the C++ coder is checked against."""
import math
import os

import numpy as np
import pytest

from training.codec import golden_indexed, rans
from training.codec import hyperprior as H
from training.codec.entropy_tables import LAPLACE_TAIL, freqs_from_counts, laplace_range, laplace_table
from training.codec.model_file import EntropyTable


@pytest.fixture(scope="module")
def tables():
    return H.scale_tables()


def in_range(t: EntropyTable, v: int) -> bool:
    return t.min_value <= v < t.min_value + t.n


def test_scale_tables_are_valid_section_3_tables(tables):
    assert len(tables) == H.SCALE_LEVELS
    for t in tables:
        assert t.freqs.dtype == np.uint16 and int(t.freqs.astype(np.int64).sum()) == 65536
        assert int(t.freqs.min()) >= 1
        assert t.n >= 3 and t.n % 2 == 1 and t.min_value == -(t.n // 2)  # symmetric −R … R
        assert -128 <= t.min_value and t.min_value + t.n - 1 <= 127
    assert tables[0].n == 3 and tables[-1].n == 255  # b = 0.11: −1 … 1; b = 64: −127 … 127


def test_scale_tables_follow_the_laplace_masses(tables):
    for b, t in zip(H.scale_table().tolist(), tables):
        f = t.freqs.astype(np.int64)
        r = t.n // 2
        assert np.abs(f[:r + 1] - f[r:-1][::-1]).max() <= 1  # symmetric (up to the leftover)
        assert np.all(np.diff(f[:r + 1]) >= -1)  # rising to the mode at 0
        p0 = -math.expm1(-0.5 / b)
        assert abs(f[r] / 65536 - p0) < (t.n + 1) / 65536 + 1e-9
        esc = math.exp(-(r + 0.5) / b)
        assert r == 127 or esc <= LAPLACE_TAIL
        assert abs(f[-1] / 65536 - esc) < (t.n + 1) / 65536 + 1e-9


def test_laplace_range_is_the_smallest_enough():
    for b in (0.11, 0.5, 1.0, 3.7, 10.0, 15.0):
        r = laplace_range(b)
        assert math.exp(-(r + 0.5) / b) <= LAPLACE_TAIL
        assert r == 1 or math.exp(-(r - 0.5) / b) > LAPLACE_TAIL
    assert laplace_range(64.0) == 127 and laplace_range(1e-3) == 1
    with pytest.raises(ValueError):
        laplace_range(0.0)
    assert np.array_equal(laplace_table(2.5).freqs, laplace_table(2.5).freqs)


def random_case(rng, tables, count):
    b = H.scale_table().double().numpy()
    idx = rng.integers(0, len(tables), count)
    vals = np.clip(np.round(rng.laplace(0.0, b[idx])), -128, 127).astype(np.int64)
    wild = rng.random(count) < 0.05
    vals[wild] = rng.integers(-128, 128, int(wild.sum()))
    return vals, idx


def test_round_trip_random_values_and_indices(tables):
    rng = np.random.default_rng(161)
    for count in (0, 1, 7, 500, 3000):
        vals, idx = random_case(rng, tables, count)
        stream = rans.encode_indexed(vals, idx, tables)
        assert len(stream) % 2 == 0 and len(stream) >= 4
        out = rans.decode_indexed(stream, idx, tables)
        assert out.dtype == np.int8 and np.array_equal(out, vals)


def test_escape_values_round_trip(tables):
    # Every int8 value through the narrowest and the widest table: most of them escape in table 0,
    # only −128 in table 63.
    vals = np.arange(-128, 128)
    for k in (0, 1, 31, 63):
        idx = np.full(vals.shape, k)
        syms = rans.symbol_list_indexed(vals, idx, tables)
        escapes = sum(not in_range(tables[k], int(v)) for v in vals)
        assert len(syms) == vals.size + 2 * escapes
        assert np.array_equal(rans.decode_indexed(rans.encode_indexed(vals, idx, tables), idx, tables), vals)
    assert sum(not in_range(tables[63], int(v)) for v in vals) == 1


def test_channel_indices_give_the_v1_stream():
    rng = np.random.default_rng(162)
    lat = np.clip(np.round(rng.laplace(0, 3, (5, 7, 4))), -128, 127).astype(np.int8)
    lat[0, 0, :] = [-128, 127, 90, -90]
    tables = [EntropyTable(-3 + c, freqs_from_counts([1 + c, 4, 9, 12, 9, 4, 1, 2])) for c in range(4)]
    idx = np.arange(lat.size) % 4
    assert rans.encode_indexed(lat, idx, tables) == rans.encode(lat, tables)


def test_compresses_like_the_model(tables):
    # Symbols drawn from their own table's Laplace cost about its entropy (well under 8 bits).
    rng = np.random.default_rng(163)
    b = H.scale_table().double().numpy()
    idx = rng.integers(0, 32, 4000)
    vals = np.clip(np.round(rng.laplace(0.0, b[idx])), -128, 127).astype(np.int64)
    bits = -sum(math.log2(int(tables[k].freqs[v - tables[k].min_value]) / 65536) for v, k in zip(vals, idx))
    stream = rans.encode_indexed(vals, idx, tables)
    assert len(stream) * 8 < bits * 1.01 + 64


def test_bad_inputs_and_corrupt_streams_are_refused(tables):
    rng = np.random.default_rng(164)
    vals, idx = random_case(rng, tables, 200)
    stream = rans.encode_indexed(vals, idx, tables)
    with pytest.raises(ValueError):
        rans.encode_indexed(vals, idx[:-1], tables)
    bad = idx.copy()
    bad[3] = len(tables)
    with pytest.raises(ValueError):
        rans.encode_indexed(vals, bad, tables)
    with pytest.raises(ValueError):
        rans.decode_indexed(stream, bad, tables)
    with pytest.raises(rans.RansError):
        rans.decode_indexed(stream[:-2], idx, tables)
    with pytest.raises(rans.RansError, match="left over"):
        rans.decode_indexed(stream + b"\x00\x00", idx, tables)
    with pytest.raises(rans.RansError):
        rans.decode_indexed(stream[:3], idx, tables)


def test_golden_files_are_what_the_script_writes():
    for name, data in golden_indexed.vectors().items():
        with open(os.path.join(golden_indexed.DEFAULT_OUT, name), "rb") as f:
            assert f.read() == data, f"{name} differs: rerun python3 -m training.codec.golden_indexed"
    total = sum(os.path.getsize(os.path.join(golden_indexed.DEFAULT_OUT, n))
                for n in os.listdir(golden_indexed.DEFAULT_OUT))
    assert total < 200_000
    idx = np.frombuffer(golden_indexed.vectors()["indices.bin"], np.uint8)
    assert set(idx.tolist()) == set(range(H.SCALE_LEVELS))
