"""Set-of-Mark overlay: every instance outlined and numbered, so a VLM can answer with mark numbers."""

from __future__ import annotations

import cv2
import numpy as np

from omnimanip_cli.reasoning.visual._text import put_centered_text, text_scale_for

# Distinct outline colours (RGB), cycled by instance id.
PALETTE: tuple[tuple[int, int, int], ...] = (
    (230, 25, 75), (60, 180, 75), (255, 225, 25), (0, 130, 200), (245, 130, 48), (145, 30, 180),
    (70, 240, 240), (240, 50, 230), (210, 245, 60), (250, 190, 212), (0, 128, 128), (170, 110, 40),
)


def mark_color(instance_id: int) -> tuple[int, int, int]:
    """The RGB colour instance ``instance_id`` is outlined in (also used for it in rerun)."""
    return PALETTE[instance_id % len(PALETTE)]


def mark_position(mask: np.ndarray) -> tuple[int, int]:
    """The mask's centroid (u, v); for a shape whose centroid falls outside it (a ring, an L), the
    interior pixel farthest from the boundary, so the number always sits on its object."""
    vs, us = np.nonzero(mask)
    u, v = int(round(us.mean())), int(round(vs.mean()))
    if mask[v, u]:
        return u, v
    dist = cv2.distanceTransform(mask.astype(np.uint8), cv2.DIST_L2, 3)
    v, u = np.unravel_index(int(np.argmax(dist)), dist.shape)
    return int(u), int(v)


def draw_set_of_marks(image: np.ndarray, labels: np.ndarray, ids: list[int] | None = None,
                      outline_px: int = 2) -> tuple[np.ndarray, dict[int, tuple[int, int]]]:
    """Outline each instance of the int label mask (0 = background) and draw its id at its mark position.

    Returns the marked copy and id -> (u, v) of each number's centre.
    """
    if labels.shape != image.shape[:2]:
        raise ValueError(f"label mask {labels.shape} does not match image {image.shape[:2]}")
    out = image.copy()
    present = [int(i) for i in np.unique(labels) if i > 0]
    ids = present if ids is None else [i for i in ids if i in present]
    positions: dict[int, tuple[int, int]] = {}
    for i in ids:
        mask = (labels == i).astype(np.uint8)
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
        cv2.drawContours(out, contours, -1, mark_color(i), outline_px)
        positions[i] = mark_position(mask.astype(bool))
    scale = text_scale_for(max(12.0, image.shape[0] / 20.0))
    for i, (u, v) in positions.items():
        (w, h), _ = cv2.getTextSize(str(i), cv2.FONT_HERSHEY_SIMPLEX, scale, 1)
        pad = 3
        cv2.rectangle(out, (u - w // 2 - pad, v - h // 2 - pad), (u + w // 2 + pad, v + h // 2 + pad), (0, 0, 0), -1)
        put_centered_text(out, str(i), (u, v), scale, color=mark_color(i))
    return out, positions
