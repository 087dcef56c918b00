import numpy as np
import pytest

from omnimanip_cli.errors import NotBuiltError
from omnimanip_cli.perception.config import GeneratorMeshParams
from omnimanip_cli.perception.generator import crop_instance, fit_to_cloud, generate_mesh


def test_without_weights_it_says_what_to_download(views, tmp_path):
    frames, _ = views
    with pytest.raises(NotBuiltError, match="TripoSR.*mesh.triposr.weights_path"):
        generate_mesh(frames, {}, np.zeros((5, 3)), GeneratorMeshParams())
    with pytest.raises(NotBuiltError, match="config.yaml and model.ckpt"):
        generate_mesh(frames, {}, np.zeros((5, 3)), GeneratorMeshParams(weights_path=str(tmp_path)))


def test_crop_and_fit(views):
    frames, labels = views
    crop = crop_instance(frames[0], labels["cam0"] == 1)
    assert crop.ndim == 3 and crop.shape[0] > 5
    v = fit_to_cloud(np.array([[0, 0, 0], [2.0, 0, 0], [0, 1.0, 1.0]]), np.array([[1.0, 1, 0], [1.1, 1, 0]]))
    assert np.isclose(np.ptp(v, axis=0).max(), 0.1)
