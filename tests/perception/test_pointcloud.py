import numpy as np

from omnimanip_cli.perception.pointcloud import camera_cloud, fuse, project, voxel_downsample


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
    assert len(fused) == sum(int((f.depth > 0).sum()) for f in frames)
    assert set(np.unique(fused.camera_index).tolist()) == {0, 1}


def test_voxel_downsample_one_point_per_voxel():
    pts = np.array([[0.0, 0, 0], [0.001, 0, 0], [0.02, 0, 0], [0.0201, 0.0001, 0]])
    assert voxel_downsample(pts, 0.01).tolist() == [0, 2]
    assert voxel_downsample(np.zeros((0, 3)), 0.01).tolist() == []
