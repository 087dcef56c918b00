import numpy as np
import pytest

from omnimanip_cli.errors import NotBuiltError
from omnimanip_cli.perception.config import GeometricSegmentParams, GroundedSamParams
from omnimanip_cli.perception.grounded_sam import dedupe, grounded_sam_segmentation, lift_masks, prompt_text


def test_without_weights_it_names_the_config_keys(views):
    frames, _ = views
    with pytest.raises(NotBuiltError, match="segment.grounded_sam.grounding_dino_path"):
        grounded_sam_segmentation(frames, GroundedSamParams(), GeometricSegmentParams())


def test_a_folder_without_a_checkpoint_is_refused(views, tmp_path):
    frames, _ = views
    params = GroundedSamParams(grounding_dino_path=str(tmp_path), sam_path=str(tmp_path))
    with pytest.raises(NotBuiltError, match="config.json missing"):
        grounded_sam_segmentation(frames, params, GeometricSegmentParams())


def test_prompt_and_dedupe():
    assert prompt_text("Cup, teapot. ") == "cup. teapot."
    m = np.zeros((3, 10, 10), bool)
    m[0, :5, :5] = m[1, :5, :4] = m[2, 6:, 6:] = True
    assert dedupe(m, np.array([0.9, 0.8, 0.5])) == [0, 2]


def test_masks_of_the_first_camera_become_labelled_instances(views):
    frames, labels = views
    masks = np.stack([labels["cam0"] == k for k in (1, 2, 3)])
    seg = lift_masks(frames, masks, ["cup", "block", "can"], GeometricSegmentParams())
    assert [i.label for i in seg.instances] == ["cup", "block", "can"]
    for inst, k in zip(seg.instances, (1, 2, 3), strict=False):
        m = seg.labels["cam1"] == inst.id
        assert (m & (labels["cam1"] == k)).sum() / max(1, m.sum()) > 0.9  # the other camera agrees
