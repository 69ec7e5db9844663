import numpy as np
import pytest
import torch

from fixtures import write_cornell, write_ocid
from training.detector.datasets import (CornellDataset, OcidGraspDataset, flip_sample,
                                        make_dataset)


def test_cornell_layout_loads_images_and_rectangles(tmp_path):
    truth = write_cornell(tmp_path, count=3)
    ds = CornellDataset(tmp_path)
    assert len(ds) == 3
    s = ds[0]
    assert s["image"].shape == (3, 240, 320) and s["image"].dtype == torch.float32
    assert 0.0 <= float(s["image"].min()) and float(s["image"].max()) <= 1.0
    np.testing.assert_allclose(s["grasps"], truth[0], atol=2e-3)  # the NaN rectangle is skipped
    assert (s["object_ids"] == 1).all()


def test_cornell_scale_halves_coordinates(tmp_path):
    truth = write_cornell(tmp_path, count=1)
    s = CornellDataset(tmp_path, scale=0.5)[0]
    assert s["image"].shape == (3, 120, 160)
    np.testing.assert_allclose(s["grasps"][:, :4], truth[0][:, :4] * 0.5, atol=2e-3)


def test_ocid_layout_assigns_objects_from_the_label_mask(tmp_path):
    truth = write_ocid(tmp_path, count=2)
    ds = make_dataset("ocid", tmp_path, split="training_0")
    assert isinstance(ds, OcidGraspDataset) and len(ds) == 2
    s = ds[1]
    np.testing.assert_allclose(s["grasps"], truth[1][0], atol=2e-3)
    np.testing.assert_array_equal(s["object_ids"], truth[1][1])


def test_missing_files_give_clear_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        CornellDataset(tmp_path / "nothing")
    with pytest.raises(FileNotFoundError):
        OcidGraspDataset(tmp_path, split="training_0")
    with pytest.raises(ValueError):
        make_dataset("imagenet", tmp_path)


def test_flip_mirrors_grasps_with_the_image(tmp_path):
    write_cornell(tmp_path, count=1)
    s = CornellDataset(tmp_path)[0]
    f = flip_sample(s, horizontal=True)
    np.testing.assert_allclose(f["grasps"][:, 0], 320 - s["grasps"][:, 0])
    back = flip_sample(f, horizontal=True)
    np.testing.assert_allclose(back["grasps"], s["grasps"], atol=1e-9)
    assert torch.equal(back["image"], s["image"])
