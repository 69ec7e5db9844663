import os

import numpy as np
import pytest

from conftest import GOLDEN
from training.codec.fixed_point import (multiplier_to_real, quantize_multiplier, rdbpot,
                                        requantize, srdhm)

I32MIN, I32MAX = -(1 << 31), (1 << 31) - 1


def srdhm_spec(a: int, b: int) -> int:
    """FORMAT.md section 1 written with Python's exact integers."""
    if a == b == I32MIN:
        return I32MAX
    ab = a * b
    nudge = (1 << 30) if ab >= 0 else (1 - (1 << 30))
    s = ab + nudge
    return int(s / 2**31) if abs(s) < 2**52 else (abs(s) >> 31) * (1 if s >= 0 else -1)


def rdbpot_spec(x: int, e: int) -> int:
    mask = (1 << e) - 1
    remainder = x & mask
    threshold = (mask >> 1) + (1 if x < 0 else 0)
    return (x >> e) + (1 if remainder > threshold else 0)


def test_srdhm_matches_spec_on_random_and_edge_values():
    rng = np.random.default_rng(0)
    a = np.concatenate([rng.integers(I32MIN, I32MAX, 2000), [I32MIN, I32MAX, 0, 1, -1]])
    b = np.concatenate([rng.integers(1 << 30, I32MAX, 2000), [I32MIN, I32MAX, 1 << 30, 1 << 30, 1 << 30]])
    got = srdhm(a, b)
    for x, y, g in zip(a.tolist(), b.tolist(), got.tolist()):
        assert g == srdhm_spec(x, y), (x, y)
    assert srdhm(np.int64(I32MIN), np.int64(I32MIN)) == I32MAX


def test_rdbpot_rounds_half_away_from_zero():
    assert rdbpot(np.int64(5), 1) == 3 and rdbpot(np.int64(-5), 1) == -3
    assert rdbpot(np.int64(6), 2) == 2 and rdbpot(np.int64(-6), 2) == -2
    assert rdbpot(np.int64(7), 0) == 7
    rng = np.random.default_rng(1)
    xs = rng.integers(I32MIN, I32MAX, 3000)
    es = rng.integers(0, 32, 3000)
    got = rdbpot(xs, es)
    for x, e, g in zip(xs.tolist(), es.tolist(), got.tolist()):
        assert g == rdbpot_spec(x, e)


@pytest.mark.parametrize("real", [0.5, 0.999, 0.25, 1e-3, 2.0**-31, 0.3333, 0.75])
def test_quantize_multiplier_encodes_the_factor(real):
    m, s = quantize_multiplier(real)
    assert (1 << 30) <= m < (1 << 31) and -31 <= s <= 0
    assert abs(multiplier_to_real(m, s) - real) <= real * 2.0**-30
    x = np.int64(1 << 28)
    assert abs(int(requantize(x, m, s)) - round(float(x) * real)) <= 1


@pytest.mark.parametrize("real", [1.0, 1.5, 0.0, -0.1, 2.0**-33, float("nan")])
def test_quantize_multiplier_refuses_unencodable(real):
    with pytest.raises(ValueError):
        quantize_multiplier(real)


def test_golden_fixed_point_cases_hold():
    lines = open(os.path.join(GOLDEN, "fixed_point.txt")).read().split("\n")
    n = 0
    for line in filter(None, lines):
        op, *args = line.split()
        vals = [int(v) for v in args]
        if op == "srdhm":
            assert srdhm_spec(vals[0], vals[1]) == vals[2], line
        elif op == "rdbpot":
            assert rdbpot_spec(vals[0], vals[1]) == vals[2], line
        else:
            assert rdbpot_spec(srdhm_spec(vals[0], vals[1]), -vals[2]) == vals[3], line
        n += 1
    assert n > 150
