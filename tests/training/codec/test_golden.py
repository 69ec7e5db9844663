import json
import os

import numpy as np
import pytest

from conftest import GOLDEN
from training.codec import int_reference, rans
from training.codec.model_file import read_model


SETS = [(GOLDEN, "random_model.egm"), (os.path.join(GOLDEN, "trained"), "encoder_0.egm")]


@pytest.mark.parametrize("folder,model_name", SETS, ids=["random", "trained"])
def test_golden_vectors_reproduce_bit_for_bit(folder, model_name):
    if not os.path.exists(os.path.join(folder, model_name)):
        pytest.skip(f"no {model_name} in {folder}")
    GOLDEN_DIR = folder
    manifest = json.load(open(os.path.join(GOLDEN_DIR, "vectors.json")))
    model = read_model(open(os.path.join(GOLDEN_DIR, model_name), "rb").read())
    assert model.model_id.hex() == manifest["model_id"]
    total_escapes = 0
    for v in manifest["vectors"]:
        rgb = np.fromfile(os.path.join(GOLDEN_DIR, v["image"]), np.uint8).reshape(v["height"], v["width"], 3)
        latent, tensors = int_reference.run_encoder(model, rgb, return_all=True)
        want = np.fromfile(os.path.join(GOLDEN_DIR, v["latent"]), np.int8).reshape(v["latent_shape_hwc"])
        assert np.array_equal(latent, want), v["name"]
        stream = open(os.path.join(GOLDEN_DIR, v["bitstream"]), "rb").read()
        assert rans.encode(latent, model.tables) == stream
        assert np.array_equal(rans.decode(stream, latent.shape[:2], model.tables), latent)
        for t in v.get("intermediate", []):
            got = tensors[t["tensor"]]
            assert list(got.shape) == t["shape_hwc"]
            assert got.tobytes() == open(os.path.join(GOLDEN_DIR, t["file"]), "rb").read()
        total_escapes += v["escapes"]
        h, w = v["height"], v["width"]
        assert v["latent_shape_hwc"][:2] == [-(-h // 8), -(-w // 8)]
    if model_name == "random_model.egm":
        assert total_escapes > 0  # its tables are narrow on purpose
    assert len(np.unique(want)) > 4  # the latent is not degenerate
