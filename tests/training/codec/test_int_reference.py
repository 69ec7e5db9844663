import numpy as np

from training.codec import int_reference as R
from training.codec.model_file import ACT_LEAKY_RELU, ACT_NONE, ACT_RELU, AddOp, ConvOp
from test_fixed_point import rdbpot_spec, srdhm_spec


def requant_spec(x, m, s):
    return rdbpot_spec(srdhm_spec(x, m), -s)


def naive_conv(x, in_zp, out_zp, op):
    in_h, in_w, _ = x.shape
    out_h = (in_h + op.pad_top + op.pad_bottom - op.k_h) // op.stride_h + 1
    out_w = (in_w + op.pad_left + op.pad_right - op.k_w) // op.stride_w + 1
    out = np.zeros((out_h, out_w, op.out_ch), np.int64)
    for out_y in range(out_h):
        for out_x in range(out_w):
            for oc in range(op.out_ch):
                acc = int(op.bias[oc])
                for ky in range(op.k_h):
                    for kx in range(op.k_w):
                        iy = out_y * op.stride_h - op.pad_top + ky
                        ix = out_x * op.stride_w - op.pad_left + kx
                        if 0 <= iy < in_h and 0 <= ix < in_w:
                            for ic in range(op.in_ch):
                                acc += (int(x[iy, ix, ic]) - in_zp) * int(op.weights[oc, ky, kx, ic])
                if op.activation == ACT_LEAKY_RELU and acc < 0:
                    v = requant_spec(acc, int(op.neg_multiplier[oc]), int(op.neg_shift[oc]))
                else:
                    v = requant_spec(acc, int(op.multiplier[oc]), int(op.shift[oc]))
                out[out_y, out_x, oc] = min(max(out_zp + v, op.act_min), op.act_max)
    return out


def random_conv(rng, activation, k=3, stride=2, pads=(1, 0, 2, 1), cin=5, cout=4, out_zp=7):
    return ConvOp(0, 1, k, k, stride, stride, *pads, cin, cout, activation,
                  out_zp if activation == ACT_RELU else -128, 127,
                  0.125 if activation == ACT_LEAKY_RELU else 0.0,
                  rng.integers(-127, 128, (cout, k, k, cin)).astype(np.int8),
                  rng.integers(-20000, 20000, cout).astype(np.int32),
                  rng.integers(1 << 30, 1 << 31, cout).astype(np.int32),
                  rng.integers(-14, -6, cout).astype(np.int32),
                  rng.integers(1 << 30, 1 << 31, cout).astype(np.int32),
                  rng.integers(-17, -9, cout).astype(np.int32))


def test_conv2d_matches_the_naive_loop_for_every_activation():
    rng = np.random.default_rng(11)
    for activation in (ACT_NONE, ACT_RELU, ACT_LEAKY_RELU):
        for k, stride, pads in ((3, 2, (1, 0, 2, 1)), (4, 4, (0, 0, 0, 0)), (1, 1, (0, 0, 0, 0))):
            op = random_conv(rng, activation, k, stride, pads)
            x = rng.integers(-128, 128, (9, 11, 5)).astype(np.int8)
            got = R.conv2d(x, -3, 7, op)
            assert np.array_equal(got.astype(np.int64), naive_conv(x, -3, 7, op)), (activation, k)
            if activation == ACT_RELU:
                assert got.min() >= 7


def test_conv2d_worst_case_accumulator_is_exact():
    # 65 536 taps of (127 − (−128)) · 127: the accumulator bound of section 1, int32-safe.
    op = ConvOp(0, 1, 16, 16, 16, 16, 0, 0, 0, 0, 256, 1, ACT_NONE, -128, 127, 0.0,
                np.full((1, 16, 16, 256), 127, np.int8), np.zeros(1, np.int32),
                np.array([1 << 30], np.int32), np.array([-31], np.int32))
    x = np.full((16, 16, 256), 127, np.int8)
    acc = 65536 * 255 * 127
    assert acc < 2**31
    assert int(R.conv2d(x, -128, 0, op)[0, 0, 0]) == min(127, requant_spec(acc, 1 << 30, -31))


def test_add_matches_the_spec():
    rng = np.random.default_rng(12)
    x1 = rng.integers(-128, 128, (3, 4, 6)).astype(np.int8)
    x2 = rng.integers(-128, 128, (3, 4, 6)).astype(np.int8)
    op = AddOp(1, 2, 3, ACT_NONE, -128, 127, 0.0, 1 << 30, 0, 1500000000, -3, 1300000000, -19)
    got = R.add(x1, 5, x2, -9, 2, op)
    for idx in np.ndindex(x1.shape):
        a = requant_spec((int(x1[idx]) - 5) << 20, op.m1, op.s1)
        b = requant_spec((int(x2[idx]) - -9) << 20, op.m2, op.s2)
        want = min(max(2 + requant_spec(a + b, op.m_out, op.s_out), -128), 127)
        assert int(got[idx]) == want
    leaky = AddOp(1, 2, 3, ACT_LEAKY_RELU, -128, 127, 0.125, 1 << 30, 0, 1 << 30, 0,
                  1 << 30, -18, 1 << 30, -21)
    got = R.add(x1, 0, x2, 0, 0, leaky)
    for idx in np.ndindex(x1.shape):
        s = requant_spec(int(x1[idx]) << 20, 1 << 30, 0) + requant_spec(int(x2[idx]) << 20, 1 << 30, 0)
        v = requant_spec(s, 1 << 30, -18) if s >= 0 else requant_spec(s, 1 << 30, -21)
        assert int(got[idx]) == min(max(v, -128), 127)


def test_input_padding_replicates_the_edge():
    rgb = np.arange(5 * 3 * 3, dtype=np.uint8).reshape(5, 3, 3)
    p = R.pad_input(rgb, 4)
    assert p.shape == (8, 4, 3)
    assert np.array_equal(p[7, 3], rgb[4, 2]) and np.array_equal(p[2, 3], rgb[2, 2])
    assert R.pad_input(p, 4) is p
