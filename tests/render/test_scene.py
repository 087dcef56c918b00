import numpy as np
import pytest
import trimesh

from omnimanip_cli.geometry.camera import intrinsics, look_at, project
from omnimanip_cli.geometry.transforms import pose
from omnimanip_cli.render.scene import PerceivedScene


def _box_scene() -> PerceivedScene:
    box = trimesh.creation.box((0.04, 0.04, 0.04))
    scene = PerceivedScene(np.array([0.0, 0.0, 1.0]), 0.0)
    scene.add("box", box.vertices, box.faces, pose(None, (0.5, 0.1, 0.02)), rgb=(0.9, 0.1, 0.1))
    scene.add("far_box", box.vertices, box.faces, pose(None, (0.4, -0.2, 0.02)))
    return scene


@pytest.mark.parametrize("principal", [None, (70.0, 40.0)])
def test_rendered_object_lands_where_the_camera_model_projects_it(principal) -> None:
    scene = _box_scene()
    W, H = 160, 120
    K = intrinsics(W, H, 60.0)
    if principal is not None:
        K[0, 2], K[1, 2] = principal
    T = look_at(np.array([0.9, 0.1, 0.6]), np.array([0.5, 0.1, 0.0]))
    view = scene.render(K, T, W, H)
    mask = view.ids == 0
    assert mask.sum() > 30
    uv, _ = project(np.array([0.5, 0.1, 0.02]), K, T)
    u, v = uv[0]
    rows, cols = np.nonzero(mask)
    assert abs(cols.mean() - u) < 1.5 and abs(rows.mean() - v) < 1.5
    # depth of the box's top face centre: camera distance along the optical axis
    top = np.array([0.5, 0.1, 0.04])
    uvt, zt = project(top, K, T)
    ut, vt = uvt[0]
    assert abs(float(view.depth[int(round(vt)), int(round(ut))]) - float(zt[0])) < 0.01
    assert (view.ids == -2).any() and view.depth[view.ids == -1].max(initial=0.0) == 0.0


def test_set_pose_moves_the_object_without_rebuilding() -> None:
    scene = _box_scene()
    W, H = 96, 72
    K = intrinsics(W, H, 60.0)
    T = look_at(np.array([0.5, 0.1, 0.4]), np.array([0.5, 0.1, 0.0]))
    before = scene.render(K, T, W, H).ids == 0
    scene.set_pose("box", pose(None, (0.5, 0.15, 0.02)))
    after = scene.render(K, T, W, H).ids == 0
    assert before.sum() > 10 and after.sum() > 10
    assert np.nonzero(after)[0].mean() != pytest.approx(np.nonzero(before)[0].mean(), abs=1.0)
