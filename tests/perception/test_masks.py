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


def test_a_one_pixel_gap_without_a_reading_inside_an_instance_is_filled():
    from omnimanip_cli.perception.masks import fill_unread_gaps

    labels = np.zeros((5, 7), np.int32)
    labels[1:4, 0:3] = 1
    labels[1:4, 4:7] = 1
    read = labels > 0
    out = fill_unread_gaps(labels, read)
    assert (out[1:4, 3] == 1).all()  # unread between two pixels of instance 1
    assert (out[0] == 0).all() and (out[4] == 0).all()  # beside the instance only on one side
    seen = read.copy()
    seen[1:4, 3] = True  # read and not the instance: the table seen between two parts
    assert (fill_unread_gaps(labels, seen)[1:4, 3] == 0).all()


def test_table_coloured_pixels_raised_under_the_table_height_stay_out_of_a_mask():
    from omnimanip_cli.perception.masks import label_image
    from omnimanip_cli.perception.plane import Plane
    from omnimanip_cli.perception.pointcloud import CameraCloud
    from omnimanip_cli.perception.table_colour import TableColour

    plane = Plane(np.array([0.0, 0.0, 1.0]), 0.0, 100)
    table = TableColour(np.array([0.38, 0.34]), 0.02, 0.03)
    beige, red = [0.67, 0.60, 0.50], [0.8, 0.1, 0.1]
    # pixel 0: the object (red, 1 cm up); 1: table colour lifted to 7 mm beside it; 2: red at 7 mm (its foot);
    # 3: table colour at 1.2 cm (above the table height: an object's reading, whatever its colour)
    points = np.array([[0.0, 0.0, 0.010], [0.004, 0.0, 0.007], [-0.004, 0.0, 0.007], [0.0, 0.004, 0.012]])
    cloud = CameraCloud("cam", points, np.array([red, beige, red, beige]), np.arange(4))
    args = dict(eps=0.01, min_height=0.006, table=table)
    kept = label_image(cloud, (1, 4), plane, points[:1], np.array([1], np.int32), **args, table_max_height=0.008)
    assert kept.reshape(-1).tolist() == [1, 0, 1, 1]
    plain = label_image(cloud, (1, 4), plane, points[:1], np.array([1], np.int32), **args)
    assert plain.reshape(-1).tolist() == [1, 1, 1, 1]
