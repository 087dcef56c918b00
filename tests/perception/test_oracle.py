import json

import numpy as np
import pytest

from omnimanip_cli.artifacts.io import write_npz_atomic, write_ply_atomic
from omnimanip_cli.errors import BadInputError
from omnimanip_cli.perception.config import GeometricSegmentParams
from omnimanip_cli.perception.oracle import (
    match_labels,
    oracle_mesh,
    oracle_segmentation,
    read_ground_truth,
    symmetry_class,
)


def fake_sim_dir(tmp_path, scene, views):
    """A RUN/sim/ folder in the format `sim capture` writes, from the synthetic scene."""
    frames, labels = views
    sim = tmp_path / "sim"
    objects = []
    for i, obj in enumerate(scene.objects):
        mesh = obj.world_mesh()
        write_ply_atomic(sim / f"{obj.name}.ply", mesh.vertices, mesh.faces)
        objects.append({"name": obj.name, "role": "task", "kind": obj.name, "label": i + 1,
                        "canonical_frame": {"T_world_canonical": obj.T_world_obj.tolist(), "extents": [0.1] * 3,
                                            "symmetry": "z" if obj.name == "can" else "none"},
                        "mesh": f"{obj.name}.ply"})
    for cam, lab in labels.items():
        write_npz_atomic(sim / f"masks_{cam}.npz", labels=lab.astype(np.int32))
    (sim / "ground_truth.json").write_text(json.dumps({"schema": "omnimanip/sim_ground_truth", "version": 1,
                                                       "objects": objects, "table_top_z": 0.0}))
    return sim


def test_oracle_segmentation_uses_sim_names(tmp_path, scene, views):
    sim = fake_sim_dir(tmp_path, scene, views)
    seg = oracle_segmentation(sim, views[0], GeometricSegmentParams())
    assert [i.label for i in seg.instances] == ["cup", "block", "can"]
    assert seg.instances[0].shape.open_top


def test_oracle_mesh_matches_by_overlap(tmp_path, scene, views):
    sim = fake_sim_dir(tmp_path, scene, views)
    _, labels = views
    mesh = oracle_mesh(sim, {c: lab == 3 for c, lab in labels.items()})
    assert mesh.method == "oracle" and len(mesh.faces) > 0
    assert match_labels({c: lab == 0 for c, lab in labels.items()}, labels) is None


def test_missing_ground_truth_says_which_run_is_needed(tmp_path):
    with pytest.raises(BadInputError, match="sim capture"):
        read_ground_truth(tmp_path)


def test_symmetry_words():
    assert (symmetry_class("z"), symmetry_class("z2"), symmetry_class("none")) == ("rotational", "bilateral", "none")
