"""Centred, outlined text: readable on any background, anchored exactly at a pixel."""

from __future__ import annotations

import cv2
import numpy as np

FONT = cv2.FONT_HERSHEY_SIMPLEX


def text_scale_for(height_px: float, text: str = "A1") -> float:
    """A font scale whose glyphs are about ``height_px`` tall."""
    (_, h), _ = cv2.getTextSize(text, FONT, 1.0, 1)
    return max(0.25, height_px / max(h, 1))


def put_centered_text(image: np.ndarray, text: str, center: tuple[int, int], scale: float,
                      color: tuple[int, int, int] = (255, 255, 255),
                      outline: tuple[int, int, int] = (0, 0, 0)) -> None:
    """Draw ``text`` so that its bounding box is centred on ``center`` (x, y), in place."""
    thickness = max(1, int(round(scale * 1.5)))
    (w, h), _ = cv2.getTextSize(text, FONT, scale, thickness)
    origin = (int(round(center[0] - w / 2)), int(round(center[1] + h / 2)))
    cv2.putText(image, text, origin, FONT, scale, outline, thickness + 2, cv2.LINE_AA)
    cv2.putText(image, text, origin, FONT, scale, color, thickness, cv2.LINE_AA)
