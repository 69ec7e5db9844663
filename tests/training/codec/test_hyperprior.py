"""Codec v2's hyperprior (training/codec/hyperprior.py): the integer scale path, the edge MAC
budget, shapes through the whole model, and a few training steps."""
import math

import torch

from training.codec import hyperprior as H
from training.codec import train_v2


def test_scale_table_is_log_spaced_between_its_limits():
    b = H.scale_table()
    assert b.shape == (H.SCALE_LEVELS,)
    assert math.isclose(float(b[0]), H.SCALE_MIN, rel_tol=1e-6)
    assert math.isclose(float(b[-1]), H.SCALE_MAX, rel_tol=1e-6)
    ratios = b[1:] / b[:-1]
    assert float(ratios.max() - ratios.min()) < 1e-5


def test_scale_index_is_an_integer_shift_of_the_int8_code():
    v = torch.arange(-128, 128)
    k = H.scale_index(v.float())
    assert k.dtype == torch.long
    assert int(k.min()) == 0 and int(k.max()) == H.SCALE_LEVELS - 1
    assert torch.equal(k, (v + 128) >> 2)  # what the C++ does on the int8 value
    assert torch.equal(H.scale_index(torch.tensor([-300.0, 300.0])), torch.tensor([0, 63]))


def test_depth_to_space_order_is_channel_then_row_then_column():
    # [1, 4, 1, 1] with channels (c=0; dy, dx) = (0,0), (0,1), (1,0), (1,1) -> a 2 x 2 block.
    x = torch.tensor([10.0, 11.0, 12.0, 13.0]).view(1, 4, 1, 1)
    assert H.depth_to_space(x).view(2, 2).tolist() == [[10.0, 11.0], [12.0, 13.0]]


def test_edge_macs_stay_within_one_and_a_half_times_v1():
    for h, w in ((240, 320), (150, 210)):
        m = H.mac_count(h, w)
        assert m["edge_total"] <= 1.5 * m["encoder"], (h, w, m)


def test_forward_shapes_bits_and_deterministic_indices():
    torch.manual_seed(0)
    codec = H.HyperCodec()
    x = torch.rand(1, 3, 240, 320)
    codec.train()
    with torch.no_grad():
        codec(x, 4.0)  # seed the activation ranges
    codec.eval()
    with torch.no_grad():
        x_hat, bpp_y, bpp_z, q, k = codec(x, 4.0, noise=False)
        _, _, _, q2, k2 = codec(x, 4.0, noise=False)
    assert x_hat.shape == x.shape
    assert q.shape == (1, 64, 30, 40) and k.shape == q.shape
    assert float(bpp_y) > 0 and float(bpp_z) > 0
    assert math.isfinite(float(bpp_y)) and math.isfinite(float(bpp_z))
    assert torch.equal(q, q2) and torch.equal(k, k2)
    assert int(k.min()) >= 0 and int(k.max()) < H.SCALE_LEVELS


def test_smoke_training_writes_a_checkpoint(tmp_path):
    assert train_v2.main(["--smoke", "--ckpt-dir", str(tmp_path)]) == 0
    ck = torch.load(tmp_path / "latest.pt", map_location="cpu")
    assert ck["step"] == 3
    assert any(k.startswith("h_s.") for k in ck["codec"])
