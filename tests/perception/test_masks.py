import numpy as np

from omnimanip_cli.perception.masks import bbox_xyxy

from .conftest import gt_label_of


def test_masks_match_the_rendered_labels(segmentation, views):
    _, labels = views
    for inst in segmentation.instances:
        g = gt_label_of(segmentation, labels, inst.id)
        inter = sum(int(((segmentation.labels[c] == inst.id) & (labels[c] == g)).sum()) for c in labels)
        union = sum(int(((segmentation.labels[c] == inst.id) | (labels[c] == g)).sum()) for c in labels)
        assert inter / union > 0.85, (inst.id, inter / union)


def test_masks_never_claim_the_table(segmentation, views):
    _, labels = views
    for cam, lab in segmentation.labels.items():
        assert np.mean(labels[cam][lab > 0] == 0) < 0.03


def test_bbox_is_inclusive():
    m = np.zeros((5, 6), bool)
    m[1:3, 2:5] = True
    assert bbox_xyxy(m) == [2, 1, 4, 2]
    assert bbox_xyxy(np.zeros((3, 3), bool)) is None
