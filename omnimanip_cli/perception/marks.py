"""Set-of-Mark visual prompt: each instance outlined and numbered on the camera image."""

from __future__ import annotations

import colorsys

import cv2
import numpy as np


def mark_color(instance_id: int) -> tuple[int, int, int]:
    """A distinct, stable RGB colour per id (golden-angle hues)."""
    r, g, b = colorsys.hsv_to_rgb((instance_id * 0.618033988749895) % 1.0, 0.85, 1.0)
    return int(r * 255), int(g * 255), int(b * 255)


def mark_anchor(mask: np.ndarray) -> tuple[int, int] | None:
    """The pixel deepest inside the mask (distance-transform maximum), where the number goes."""
    if not mask.any():
        return None
    dist = cv2.distanceTransform(np.pad(mask.astype(np.uint8), 1), cv2.DIST_L2, 3)[1:-1, 1:-1]
    y, x = np.unravel_index(int(np.argmax(dist)), dist.shape)
    return int(x), int(y)


def draw_marks(rgb: np.ndarray, labels: np.ndarray, ids: list[int], alpha: float = 0.35) -> np.ndarray:
    """The image with each instance tinted, outlined and numbered with its id (RGB uint8)."""
    out = np.asarray(rgb, np.uint8).copy()
    h, w = labels.shape
    scale = max(0.35, min(w, h) / 480.0)
    thickness = max(1, int(round(2 * scale)))
    for iid in ids:
        mask = labels == iid
        if not mask.any():
            continue
        color = np.array(mark_color(iid), np.float32)
        out[mask] = ((1 - alpha) * out[mask] + alpha * color).astype(np.uint8)
        contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        cv2.drawContours(out, contours, -1, tuple(int(c) for c in color), thickness)
    for iid in ids:
        anchor = mark_anchor(labels == iid)
        if anchor is None:
            continue
        text = str(iid)
        (tw, th), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, 0.8 * scale, thickness)
        x = int(np.clip(anchor[0] - tw // 2, 0, max(0, w - tw - 2)))
        y = int(np.clip(anchor[1] + th // 2, th + 2, h - 2))
        cv2.rectangle(out, (x - 2, y - th - 2), (x + tw + 2, y + base), (0, 0, 0), -1)
        cv2.putText(out, text, (x, y), cv2.FONT_HERSHEY_SIMPLEX, 0.8 * scale, (255, 255, 255), thickness,
                    cv2.LINE_AA)
    return out
