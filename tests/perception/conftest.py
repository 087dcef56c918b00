"""Synthetic scenes shared by the perception tests (ray cast once per session: cheap and exact)."""

from __future__ import annotations

import numpy as np
import pytest

from omnimanip_cli.perception.config import CompletionMeshParams, GeometricSegmentParams
from omnimanip_cli.perception.segmentation import SceneSegmentation, segment_scene
from omnimanip_cli.perception.synthetic import SyntheticScene, demo_scene, render_views


@pytest.fixture(scope="session")
def scene() -> SyntheticScene:
    return demo_scene(0)


@pytest.fixture(scope="session")
def views(scene: SyntheticScene):
    """(frames, ground-truth label images) at 160x120 from two cameras."""
    return render_views(scene, 160, 120)


@pytest.fixture(scope="session")
def segmentation(views) -> SceneSegmentation:
    frames, _ = views
    # exact synthetic depth: feet join masks down to 2 mm (the default 6 mm is set for a D435-class camera)
    return segment_scene(frames, GeometricSegmentParams(mask_min_height=0.002))


@pytest.fixture
def mesh_params() -> CompletionMeshParams:
    return CompletionMeshParams()


def gt_label_of(seg: SceneSegmentation, labels: dict[str, np.ndarray], iid: int) -> int:
    """Ground-truth label that an instance overlaps most."""
    votes: dict[int, int] = {}
    for cam, lab in seg.labels.items():
        values, counts = np.unique(labels[cam][lab == iid], return_counts=True)
        for v, c in zip(values.tolist(), counts.tolist(), strict=False):
            votes[v] = votes.get(v, 0) + c
    return max(votes, key=votes.get)
