import pytest
import trimesh
from scipy.spatial import cKDTree

from omnimanip_cli.perception.errors import TooSparseError
from omnimanip_cli.perception.reconstruction import reconstruct

from .conftest import gt_label_of


def test_meshes_are_closed_and_close_to_the_true_shapes(segmentation, views, scene, mesh_params):
    frames, labels = views
    for inst in segmentation.instances:
        mesh = reconstruct(inst.points, inst.viewpoints, segmentation.plane, frames, mesh_params)
        assert mesh.watertight
        truth = scene.objects[gt_label_of(segmentation, labels, inst.id) - 1].world_mesh()
        pa = trimesh.Trimesh(mesh.vertices, mesh.faces).sample(3000)
        pb = truth.sample(3000)
        chamfer = 0.5 * (cKDTree(pb).query(pa)[0].mean() + cKDTree(pa).query(pb)[0].mean())
        assert chamfer < 0.008, (inst.id, chamfer)


def test_too_few_points_is_a_clear_error(segmentation, views, mesh_params):
    frames, _ = views
    inst = segmentation.instances[0]
    with pytest.raises(TooSparseError, match="min_points"):
        reconstruct(inst.points[:10], inst.viewpoints[:10], segmentation.plane, frames, mesh_params)
