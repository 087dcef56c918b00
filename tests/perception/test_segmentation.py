import numpy as np
import pytest

from omnimanip_cli.perception.config import GeometricSegmentParams
from omnimanip_cli.perception.errors import NothingOnPlaneError
from omnimanip_cli.perception.segmentation import segment_scene
from omnimanip_cli.perception.synthetic import SyntheticScene, render_views


def test_three_objects_found_with_masks_in_both_cameras(segmentation):
    assert len(segmentation.instances) == 3
    assert [i.id for i in segmentation.instances] == [1, 2, 3]
    assert segmentation.plane.normal[2] > 0.999
    for inst in segmentation.instances:
        assert inst.flagged is None
        assert all(p > 50 for p in inst.pixels.values())
        assert np.all(np.isfinite(inst.shape.center))
    for lab in segmentation.labels.values():
        assert lab.dtype == np.int32 and set(np.unique(lab).tolist()) <= {0, 1, 2, 3}


def test_empty_table_is_a_clear_error():
    frames, _ = render_views(SyntheticScene(objects=[]), 80, 60)
    with pytest.raises(NothingOnPlaneError, match="nothing stands on the support plane"):
        segment_scene(frames, GeometricSegmentParams())


def test_an_instance_seen_by_few_pixels_is_flagged(views):
    frames, _ = views
    seg = segment_scene(frames, GeometricSegmentParams(min_mask_pixels=100000))
    assert seg.instances and all(i.flagged and "pixels" in i.flagged for i in seg.instances)
