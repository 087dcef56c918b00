"""Principal axes drawn as labelled arrows on an object render (paper 3.2, direction captioning)."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from omnimanip_cli.geometry.camera import project
from omnimanip_cli.reasoning.visual._text import put_centered_text, text_scale_for

AXIS_COLORS: dict[str, tuple[int, int, int]] = {"red": (230, 30, 30), "green": (30, 190, 60), "blue": (40, 90, 240),
                                                "orange": (250, 140, 20), "purple": (150, 60, 200),
                                                "teal": (20, 170, 170), "magenta": (230, 40, 160),
                                                "olive": (130, 130, 20), "brown": (140, 80, 30),
                                                "pink": (250, 130, 180), "navy": (20, 40, 130),
                                                "lime": (120, 220, 40)}
NEAR_M = 1e-3


def draw_axis_arrows(image: np.ndarray, K: np.ndarray, T_world_cam: np.ndarray, origin: Sequence[float],
                     axes: np.ndarray, length: float = 0.1, labels: Sequence[str] = ("x", "y", "z"),
                     colors: Sequence[str] = ("red", "green", "blue"),
                     ) -> tuple[np.ndarray, dict[str, tuple[float, float]]]:
    """Draw each axis (rows of ``axes``, world frame) as an arrow of ``length`` m from ``origin``.

    Returns the copy and label -> tip pixel (u, v). An arrow pointing behind the camera is cut at the
    near plane; an origin behind the camera is an error.
    """
    axes = np.asarray(axes, dtype=float).reshape(-1, 3)
    if len(labels) < len(axes) or len(colors) < len(axes):
        raise ValueError("give one label and one colour per axis")
    o = np.asarray(origin, dtype=float)
    (o_uv,), (o_z,) = project(K=K, T_world_cam=T_world_cam, points_world=o[None])
    if o_z <= NEAR_M:
        raise ValueError(f"the arrows' origin is behind the camera (depth {o_z:.3f} m)")
    out = image.copy()
    scale = text_scale_for(max(10.0, image.shape[0] / 32.0))
    tips: dict[str, tuple[float, float]] = {}
    for axis, label, colour in zip(axes, labels[:len(axes)], colors[:len(axes)], strict=True):
        d = axis / max(np.linalg.norm(axis), 1e-12)
        tip = o + length * d
        z = project(K=K, T_world_cam=T_world_cam, points_world=tip[None])[1][0]
        if z <= NEAR_M:  # cut where the arrow crosses the near plane
            t = (o_z - 2 * NEAR_M) / max(o_z - z, 1e-12)
            tip = o + t * length * d
        (uv,), _ = project(K=K, T_world_cam=T_world_cam, points_world=tip[None])
        rgb = AXIS_COLORS.get(colour, (255, 255, 255))
        p0 = (int(round(o_uv[0])), int(round(o_uv[1])))
        p1 = (int(round(uv[0])), int(round(uv[1])))
        cv2.arrowedLine(out, p0, p1, rgb, max(2, image.shape[0] // 160), cv2.LINE_AA, tipLength=0.15)
        direction = np.subtract(p1, p0).astype(float)
        n = np.linalg.norm(direction)
        offset = direction / n * 14.0 if n > 1e-6 else np.array([0.0, -14.0])
        put_centered_text(out, label, (int(round(p1[0] + offset[0])), int(round(p1[1] + offset[1]))), scale, rgb)
        tips[label] = (float(uv[0]), float(uv[1]))
    return out, tips
