"""Adapter seat for a single-view 3D generator (TripoSR-style): image crop -> mesh, scaled to the cloud.

This package ships no generator weights. With ``mesh.triposr.weights_path`` pointing at a local
TripoSR checkpoint folder (config.yaml + model.ckpt from the stabilityai/TripoSR release) and the
``tsr`` package importable, the crop of the instance is meshed and fitted to the instance's fused
cloud (scale and position); without them the backend fails and says what to download.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.perception.config import GeneratorMeshParams
from omnimanip_cli.perception.reconstruction import ReconstructedMesh

DOWNLOAD_HINT = ("download a TripoSR checkpoint (stabilityai/TripoSR: config.yaml and model.ckpt) to a local folder, "
                 "install its `tsr` package, and set mesh.triposr.weights_path to that folder; or use "
                 "mesh.backend=completion (no weights needed)")


def crop_instance(frame: CameraFrame, mask: np.ndarray, pad: float = 0.15, background: int = 127) -> np.ndarray:
    """Square RGB crop around the mask with the rest grey: the input a single-view generator expects."""
    ys, xs = np.nonzero(mask)
    if len(xs) == 0:
        raise ValueError("empty mask")
    cx, cy = (xs.min() + xs.max()) / 2.0, (ys.min() + ys.max()) / 2.0
    half = max(xs.max() - xs.min(), ys.max() - ys.min()) * (0.5 + pad) + 1
    img = np.where(mask[..., None], np.asarray(frame.rgb), np.uint8(background)).astype(np.uint8)
    x0, x1 = int(max(0, cx - half)), int(min(frame.width, cx + half))
    y0, y1 = int(max(0, cy - half)), int(min(frame.height, cy + half))
    return img[y0:y1, x0:x1]


def fit_to_cloud(vertices: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Scale and translate a generated mesh (arbitrary units) onto the instance's observed points."""
    v_ext = np.ptp(vertices, axis=0).max()
    p_ext = np.ptp(points, axis=0).max()
    scale = p_ext / v_ext if v_ext > 0 else 1.0
    v = (vertices - vertices.mean(axis=0)) * scale
    return v + points.mean(axis=0)


def generate_mesh(frames: Sequence[CameraFrame], masks: dict[str, np.ndarray], points: np.ndarray,
                  params: GeneratorMeshParams) -> ReconstructedMesh:
    from omnimanip_cli.errors import NotBuiltError

    if not params.weights_path:
        raise NotBuiltError(f"mesh: the triposr backend needs local weights: {DOWNLOAD_HINT}")
    folder = Path(params.weights_path)
    if not (folder / "config.yaml").is_file() or not (folder / "model.ckpt").is_file():
        raise NotBuiltError(f"mesh: {folder} does not hold config.yaml and model.ckpt "
                            f"(mesh.triposr.weights_path): {DOWNLOAD_HINT}")
    try:
        from tsr.system import TSR  # type: ignore[import-not-found]
    except ImportError as e:
        raise NotBuiltError(f"mesh: the `tsr` package is not installed: {DOWNLOAD_HINT}") from e
    best = max(frames, key=lambda f: int(masks[f.name].sum()))
    crop = crop_instance(best, masks[best.name])
    model = TSR.from_pretrained(str(folder), config_name="config.yaml", weight_name="model.ckpt").to(params.device)
    from PIL import Image

    scene_codes = model([Image.fromarray(crop)], device=params.device)
    mesh = model.extract_mesh(scene_codes, resolution=128)[0]
    v = fit_to_cloud(np.asarray(mesh.vertices, float), points)
    import trimesh

    tm = trimesh.Trimesh(v, np.asarray(mesh.faces), process=True)
    return ReconstructedMesh(vertices=np.asarray(tm.vertices), faces=np.asarray(tm.faces), completion="none",
                             watertight=bool(tm.is_watertight), method="triposr")
