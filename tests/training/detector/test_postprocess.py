import torch

from training.detector import boxes as B
from training.detector.config import DetectorConfig
from training.detector.model import GraspDetector
from training.detector.postprocess import detect


def test_encode_decode_round_trip():
    cfg = DetectorConfig()
    anchors = torch.tensor([[0.0, 0.0, 16.0, 16.0], [10.0, 20.0, 74.0, 36.0]])
    boxes = torch.tensor([[2.0, 3.0, 30.0, 12.0], [0.0, 25.0, 90.0, 33.0]])
    for w in (cfg.rpn_box_weights, cfg.head_box_weights):
        back = B.decode(B.encode(boxes, anchors, w), anchors, w, cfg.box_clip)
        torch.testing.assert_close(back, boxes, atol=1e-4, rtol=0)


def test_anchor_grid_order_matches_the_documented_layout():
    cfg = DetectorConfig()
    a = B.grid_anchors(cfg, 2, 3)
    assert a.shape == (2 * 3 * 9, 4)
    c = a[(1 * 3 + 2) * 9]
    assert float((c[0] + c[2]) / 2) == 40.0 and float((c[1] + c[3]) / 2) == 24.0


def test_detect_outputs_are_consistent():
    torch.manual_seed(0)
    cfg = DetectorConfig(width=0.25)
    model = GraspDetector(cfg).eval()
    out = detect(model, torch.rand(1, 3, 240, 320))
    assert out["features"].shape == (1, cfg.feature_channels, 15, 20)
    assert len(out["proposals"]) <= cfg.post_nms_top_n_test
    assert torch.all(out["proposal_scores"][:-1] >= out["proposal_scores"][1:])
    assert len(out["grasps"]) <= cfg.max_grasps
    assert torch.all((out["classes"] >= 1) & (out["classes"] <= cfg.num_angle_bins))
    assert torch.all(out["scores"][:-1] >= out["scores"][1:])


def test_resnet50_option_builds_the_paper_backbone():
    cfg = DetectorConfig(backbone="resnet50")
    model = GraspDetector(cfg).eval()
    with torch.no_grad():
        features, logits, deltas = model.backbone_rpn(torch.rand(1, 3, 64, 96))
    assert features.shape == (1, 1024, 4, 6)
    assert logits.shape == (1, cfg.num_anchors, 4, 6) and deltas.shape == (1, 4 * cfg.num_anchors, 4, 6)
