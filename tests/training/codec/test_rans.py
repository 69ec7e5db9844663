import numpy as np
import pytest

from training.codec import rans
from training.codec.entropy_tables import freqs_from_counts, table_from_values, tables_from_latents
from training.codec.model_file import EntropyTable


def test_freqs_sum_and_floor_and_determinism():
    for counts in ([0, 0, 0], [1, 0], [10**12, 1, 0, 5], list(range(300)), [3] * 65536):
        f = freqs_from_counts(counts)
        assert f.dtype == np.uint16 and int(f.sum()) == 65536 and f.min() >= 1
        assert np.array_equal(f, freqs_from_counts(counts))
    f = freqs_from_counts([1, 2, 1])
    assert f[1] > f[0] and f[0] == f[2]
    assert list(freqs_from_counts([1, 0])) == [65535, 1]
    for bad in ([], [5], [1, -1], [1] * 65537):
        with pytest.raises(ValueError):
            freqs_from_counts(bad)


def test_round_trip_with_escapes_on_both_sides():
    rng = np.random.default_rng(5)
    lat = np.clip(np.round(rng.laplace(0, 3, (6, 9, 5))), -128, 127).astype(np.int8)
    lat[0, 0, :] = [-128, 127, 100, -100, 0]
    tables = [EntropyTable(-3, freqs_from_counts([1, 4, 9, 12, 9, 4, 1, 1])) for _ in range(5)]
    syms = rans.symbol_list(lat.astype(np.int64), tables)
    n_escapes = int(((lat < -3) | (lat > 3)).sum())
    assert n_escapes > 10 and len(syms) == lat.size + 2 * n_escapes
    stream = rans.encode(lat, tables)
    assert len(stream) % 2 == 0
    assert np.array_equal(rans.decode(stream, (6, 9), tables), lat)


def test_round_trip_measured_tables_and_compression():
    rng = np.random.default_rng(6)
    lat = np.clip(np.round(rng.laplace(0, 0.7, (30, 40, 8))), -128, 127).astype(np.int8)
    tables = tables_from_latents([lat])
    stream = rans.encode(lat, tables)
    assert np.array_equal(rans.decode(stream, (30, 40), tables), lat)
    # Empirical entropy of a Laplace(0.7) integer source is about 1.9 bits; rANS adds little.
    assert len(stream) * 8 / lat.size < 2.2


def test_single_symbol_channel_costs_almost_nothing():
    lat = np.zeros((40, 40, 1), np.int8)
    tables = [table_from_values(lat)]
    assert tables[0].n == 1
    stream = rans.encode(lat, tables)
    assert len(stream) == 4
    assert np.array_equal(rans.decode(stream, (40, 40), tables), lat)


def corrupt_cases():
    rng = np.random.default_rng(7)
    lat = np.clip(np.round(rng.laplace(0, 2, (8, 8, 3))), -128, 127).astype(np.int8)
    tables = tables_from_latents([lat], max_symbols=5)
    return lat, tables, rans.encode(lat, tables)


def test_truncated_stream_is_refused():
    lat, tables, stream = corrupt_cases()
    with pytest.raises(rans.RansError):
        rans.decode(stream[:-2], (8, 8), tables)
    with pytest.raises(rans.RansError):
        rans.decode(stream[:3], (8, 8), tables)


def test_trailing_bytes_are_refused():
    lat, tables, stream = corrupt_cases()
    with pytest.raises(rans.RansError, match="left over"):
        rans.decode(stream + b"\x00\x00", (8, 8), tables)


def test_flipped_bits_are_detected_or_change_nothing_silently():
    lat, tables, stream = corrupt_cases()
    refused = 0
    for i in range(len(stream)):
        bad = bytearray(stream)
        bad[i] ^= 0x10
        try:
            out = rans.decode(bytes(bad), (8, 8), tables)
        except rans.RansError:
            refused += 1
            continue
        assert not np.array_equal(out, lat) or bytes(bad) == stream
    assert refused > len(stream) // 2
