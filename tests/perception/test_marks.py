import numpy as np

from omnimanip_cli.perception.marks import draw_marks, mark_anchor, mark_color


def test_marks_tint_outline_and_number_each_instance():
    rgb = np.full((60, 80, 3), 128, np.uint8)
    labels = np.zeros((60, 80), np.int32)
    labels[10:30, 10:30] = 1
    labels[35:55, 45:75] = 2
    out = draw_marks(rgb, labels, [1, 2])
    assert out.shape == rgb.shape and out.dtype == np.uint8
    assert not np.array_equal(out[labels == 1], rgb[labels == 1])
    assert np.array_equal(out[0:5, 0:5], rgb[0:5, 0:5])  # background untouched away from marks
    assert mark_color(1) != mark_color(2)


def test_anchor_is_inside_the_mask():
    mask = np.zeros((20, 20), bool)
    mask[5:15, 2:8] = True
    x, y = mark_anchor(mask)
    assert mask[y, x]
    assert mark_anchor(np.zeros((4, 4), bool)) is None
