import numpy as np

from omnimanip_cli.perception.pointcloud import (
    camera_cloud,
    clean_depth,
    far_edge_pixels,
    fuse,
    project,
    voxel_downsample,
)


def test_backproject_then_project_returns_the_pixels(views):
    frames, _ = views
    frame = frames[0]
    cloud = camera_cloud(frame)
    uv, z, inside = project(cloud.points, frame)
    assert inside.all()
    v, u = np.divmod(cloud.pixels, frame.width)
    assert np.array_equal(uv[:, 0], u) and np.array_equal(uv[:, 1], v)
    assert np.allclose(z, frame.depth.reshape(-1)[cloud.pixels], atol=1e-5)


def test_fuse_keeps_camera_of_each_point(views):
    frames, _ = views
    fused = fuse(frames)
    assert len(fused) == sum(int((clean_depth(f.depth) > 0).sum()) for f in frames)
    assert set(np.unique(fused.camera_index).tolist()) == {0, 1}


def test_voxel_downsample_one_point_per_voxel():
    pts = np.array([[0.0, 0, 0], [0.001, 0, 0], [0.02, 0, 0], [0.0201, 0.0001, 0]])
    assert voxel_downsample(pts, 0.01).tolist() == [0, 2]
    assert voxel_downsample(np.zeros((0, 3)), 0.01).tolist() == []


def _plane_depth(h: int = 120, w: int = 160) -> np.ndarray:
    v, u = np.mgrid[0:h, 0:w]
    return (1.0 + 0.002 * v + 0.001 * u).astype(np.float32)


def test_clean_depth_leaves_an_exact_surface_alone():
    depth = _plane_depth()
    assert np.allclose(clean_depth(depth), depth, rtol=1e-4)


def test_clean_depth_drops_isolated_flying_pixels_and_keeps_holes():
    depth = _plane_depth()
    depth[40, 50] = 0.7  # a flying pixel between a near edge and the plane
    depth[80:82, 90] = 1.6
    depth[10:14, 10:14] = 0.0
    out = clean_depth(depth)
    assert out[40, 50] == 0.0 and (out[80:82, 90] == 0.0).all()
    assert (out[10:14, 10:14] == 0.0).all() and (out[60:70, 60:70] > 0).all()


def test_clean_depth_smooths_noise_but_keeps_a_step():
    rng = np.random.default_rng(0)
    clean = _plane_depth()
    clean[:, 80:] -= 0.05  # a 5 cm step: an object's front against the table
    noisy = clean + rng.normal(0.0, 0.004, clean.shape).astype(np.float32)
    out = clean_depth(noisy)
    inner = np.s_[5:-5, list(range(5, 75)) + list(range(85, 155))]
    assert np.std((out - clean)[inner]) < 0.5 * np.std((noisy - clean)[inner])
    assert np.all(np.abs(out[:, 82:] - clean[:, 82:])[5:-5] < 0.02)  # no averaging across the step


def test_the_far_side_of_an_edge_and_its_flying_pixel_are_found():
    depth = np.full((60, 100), 1.0, np.float32)  # the table
    depth[20:40, 40:60] = 0.8  # an object in front of it
    depth[30, 39] = 0.985  # a flying pixel beside the object, within the speckle tolerance of the table
    far = far_edge_pixels(depth)
    assert far[30, 39] and far[20:40, 39].all() and far[20:40, 60].all()
    assert not far[20:40, 40:60].any()  # the near side is no far edge
    assert not far[20:40, 37].any() and not far[5:15, :].any()  # nor the table two pixels off



def test_a_surface_at_a_grazing_angle_is_no_edge():
    rows = np.arange(60, dtype=np.float32)[:, None]
    depth = np.repeat(np.exp(0.04 * rows), 80, axis=1).astype(np.float32)  # 4 percent farther per row
    assert far_edge_pixels(depth).mean() < 0.05
