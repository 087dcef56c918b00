"""Visual prompts: the grid's label <-> pixel mapping, Set-of-Mark numbers, axis arrows."""

from __future__ import annotations

import numpy as np
import pytest

from omnimanip_cli.geometry.camera import project
from omnimanip_cli.reasoning.visual.arrows import draw_axis_arrows
from omnimanip_cli.reasoning.visual.grid import (
    CartesianGrid,
    cell_label_valid,
    column_index,
    column_letters,
    parse_cell_label,
)
from omnimanip_cli.reasoning.visual.marks import draw_set_of_marks, mark_position


@pytest.mark.parametrize("size,rows,cols", [((480, 640), 8, 8), ((241, 319), 7, 9), ((200, 200), 10, 10)])
def test_grid_label_maps_back_to_the_pixel_it_was_drawn_at(size: tuple[int, int], rows: int, cols: int) -> None:
    h, w = size
    grid = CartesianGrid(width=w, height=h, rows=rows, cols=cols)
    image = np.zeros((h, w, 3), np.uint8)
    drawn = grid.draw(image)
    for label in grid.labels():
        u, v = grid.cell_center(label)
        assert grid.label_at(u, v) == label
        u0, v0, u1, v1 = grid.cell_bounds(label)
        assert u0 <= u < u1 and v0 <= v < v1
        # the label's ink is centred on that pixel (bounding box of bright text pixels in the cell)
        cell = drawn[v0 + 1:v1 - 1, u0 + 1:u1 - 1].max(axis=2) > 100
        vs, us = np.nonzero(cell)
        assert len(us), label
        assert abs((us.min() + us.max()) / 2 + u0 + 1 - u) <= 2.0
        assert abs((vs.min() + vs.max()) / 2 + v0 + 1 - v) <= 2.0


def test_grid_cells_tile_the_image() -> None:
    grid = CartesianGrid(width=103, height=57, rows=5, cols=7)
    labels = {grid.label_at(u, v) for u in range(103) for v in range(57)}
    assert labels == set(grid.labels())
    assert grid.label_at(0, 0) == "A1" and grid.label_at(102, 56) == "G5"
    with pytest.raises(ValueError):
        grid.label_at(103, 0)


def test_cell_labels() -> None:
    assert [column_letters(i) for i in (0, 25, 26, 27)] == ["A", "Z", "AA", "AB"]
    assert all(column_index(column_letters(i)) == i for i in range(60))
    assert parse_cell_label("c4") == (3, 2)
    assert cell_label_valid("H8", 8, 8) and not cell_label_valid("I1", 8, 8) and not cell_label_valid("4C", 8, 8)
    with pytest.raises(ValueError):
        parse_cell_label("A0")


def test_set_of_marks_numbers_each_instance_on_itself() -> None:
    labels = np.zeros((120, 160), np.int32)
    labels[20:60, 20:70] = 1
    labels[70:110, 90:150] = 2
    ring = np.zeros_like(labels, bool)  # a ring: its centroid is in the hole
    yy, xx = np.mgrid[:120, :160]
    ring[((yy - 35) ** 2 + (xx - 120) ** 2 <= 22 ** 2) & ((yy - 35) ** 2 + (xx - 120) ** 2 >= 14 ** 2)] = True
    labels[ring] = 3
    image = np.full((120, 160, 3), 90, np.uint8)
    marked, positions = draw_set_of_marks(image, labels)
    assert set(positions) == {1, 2, 3}
    assert positions[1] == (44, 40) and positions[2] == (120, 90)
    for i, (u, v) in positions.items():
        assert labels[v, u] == i
    assert not np.array_equal(marked, image) and np.array_equal(image, np.full_like(image, 90))
    with pytest.raises(ValueError):
        draw_set_of_marks(image, labels[:10])


def test_mark_position_is_the_centroid_when_inside() -> None:
    mask = np.zeros((50, 50), bool)
    mask[10:20, 30:41] = True
    assert mark_position(mask) == (35, 14) or mark_position(mask) == (35, 15)


def _camera() -> tuple[np.ndarray, np.ndarray]:
    K = np.array([[300.0, 0, 159.5], [0, 300.0, 119.5], [0, 0, 1]])
    T = np.eye(4)  # camera at 1 m above the origin looking down: z_cam = -z_world
    T[:3, :3] = np.diag([1.0, -1.0, -1.0])
    T[2, 3] = 1.0
    return K, T


def test_projection_and_arrow_tips() -> None:
    K, T = _camera()
    uv, z = project(K=K, T_world_cam=T, points_world=np.array([[0, 0, 0], [0.1, 0, 0], [0, 0.1, 0]]))
    assert np.allclose(z, 1.0)
    assert np.allclose(uv, [[159.5, 119.5], [189.5, 119.5], [159.5, 89.5]])
    image = np.zeros((240, 320, 3), np.uint8)
    out, tips = draw_axis_arrows(image, K, T, origin=[0, 0, 0], axes=np.eye(3), length=0.1)
    assert np.allclose(tips["x"], (189.5, 119.5)) and np.allclose(tips["y"], (159.5, 89.5))
    assert np.allclose(tips["z"], (159.5, 119.5))  # pointing at the camera: a dot at the origin
    # the x arrow is drawn red along its shaft
    r, g, b = out[119, 175]
    assert r > 150 and g < 100 and b < 100


def test_arrow_origin_behind_the_camera_is_an_error() -> None:
    K, T = _camera()
    with pytest.raises(ValueError, match="behind the camera"):
        draw_axis_arrows(np.zeros((240, 320, 3), np.uint8), K, T, origin=[0, 0, 2.0], axes=np.eye(3))


def test_arrow_towards_the_camera_is_cut_at_the_near_plane() -> None:
    K, T = _camera()
    _, tips = draw_axis_arrows(np.zeros((240, 320, 3), np.uint8), K, T, origin=[0.05, 0, 0.5],
                               axes=np.array([[0, 0, 1.0]]), length=2.0, labels=["up"], colors=["blue"])
    assert np.all(np.isfinite(tips["up"]))


def test_a_small_object_gets_its_number_beside_it_with_a_leader_line_and_a_thin_outline() -> None:
    from omnimanip_cli.reasoning.visual.marks import mark_color

    labels = np.zeros((120, 160), np.int32)
    labels[60:68, 80:88] = 1  # 8x8 px: any number drawn on it would hide it
    labels[10:50, 10:60] = 2  # large: its number sits on it
    image = np.full((120, 160, 3), 90, np.uint8)
    image[labels == 1] = (200, 200, 200)
    marked, positions = draw_set_of_marks(image, labels)
    assert labels[positions[1][1], positions[1][0]] == 1 and labels[positions[2][1], positions[2][0]] == 2
    inner = np.zeros_like(labels, bool)
    inner[61:67, 81:87] = True  # inside the 1 px outline
    assert np.array_equal(marked[inner], image[inner])  # nothing drawn over the small object
    colour = np.all(marked == mark_color(1), axis=-1)
    far = np.ones_like(labels, bool)
    far[55:73, 75:93] = False
    assert (colour & far).any()  # its number or leader line lies outside its neighbourhood
    big_inner = np.zeros_like(labels, bool)
    big_inner[11:49, 11:59] = True
    assert not np.array_equal(marked[big_inner], image[big_inner])  # the large one's number is on it
