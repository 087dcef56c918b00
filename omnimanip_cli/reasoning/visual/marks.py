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


def _box(center: tuple[int, int], size: tuple[int, int]) -> tuple[int, int, int, int]:
    (u, v), (w, h) = center, size
    return u - w // 2, v - h // 2, u + (w + 1) // 2, v + (h + 1) // 2  # x0, y0, x1, y1 (exclusive)


def _overlap(box: tuple[int, int, int, int], occupied: np.ndarray) -> int:
    x0, y0, x1, y1 = box
    h, w = occupied.shape
    inside = occupied[max(0, y0):max(0, min(h, y1)), max(0, x0):max(0, min(w, x1))]
    off_image = (x1 - x0) * (y1 - y0) - inside.size  # a label cut by the image border is unreadable
    return int(inside.sum()) + 4 * off_image


def label_center(mask: np.ndarray, anchor: tuple[int, int], size: tuple[int, int], occupied: np.ndarray,
                 max_cover: float = 0.25, gap: int = 3) -> tuple[int, int]:
    """Where an instance's label goes: on its anchor when the label hides at most ``max_cover`` of the
    object, else beside it (the free spot around it that overlaps fewest object pixels and labels), so
    that no mark hides the object it names. ``occupied``: pixels of every object and placed label."""
    on = _box(anchor, size)
    if _overlap(on, mask) <= max_cover * mask.sum():
        return anchor
    vs, us = np.nonzero(mask)
    reach = float(np.max(np.hypot(us - anchor[0], vs - anchor[1]))) if len(us) else 0.0
    best: tuple[int, int, tuple[int, int]] | None = None
    for ring in range(4):
        radius = reach + 0.5 * float(np.hypot(*size)) + gap + ring * 0.5 * max(size)
        for k, angle in enumerate(np.radians([-45, 0, -90, 45, 180, -135, 90, 135])):  # up-right first
            c = (int(round(anchor[0] + radius * np.cos(angle))), int(round(anchor[1] + radius * np.sin(angle))))
            score = (_overlap(_box(c, size), occupied), ring * 8 + k, c)
            if best is None or score[:2] < best[:2]:
                best = score
        if best is not None and best[0] == 0:
            break
    return best[2] if best else anchor


def _leader_end(box: tuple[int, int, int, int], anchor: tuple[int, int]) -> tuple[int, int]:
    """The point of the label's box nearest the anchor: where its leader line starts."""
    x0, y0, x1, y1 = box
    return int(np.clip(anchor[0], x0, x1 - 1)), int(np.clip(anchor[1], y0, y1 - 1))


def draw_set_of_marks(image: np.ndarray, labels: np.ndarray, ids: list[int] | None = None,
                      outline_px: int = 1, max_cover: float = 0.25) -> tuple[np.ndarray, dict[int, tuple[int, int]]]:
    """Outline each instance of the int label mask (0 = background) thinly and number it.

    The number sits on the instance's mark position when it hides at most ``max_cover`` of the
    object; a small object gets its number beside it, joined to it by a thin leader line, so that no
    mark hides what it names. Returns the marked copy and id -> (u, v) of each mark position (the
    point on the object the number or its leader line marks).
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
    occupied = labels > 0
    pad = 3
    # the smallest objects first: they need the free space next to them most
    for i in sorted(positions, key=lambda k: int((labels == k).sum())):
        (w, h), _ = cv2.getTextSize(str(i), cv2.FONT_HERSHEY_SIMPLEX, scale, 1)
        size = (w + 2 * pad, h + 2 * pad)
        anchor = positions[i]
        c = label_center(labels == i, anchor, size, occupied, max_cover)
        box = _box(c, size)
        if c != anchor:  # the leader runs from the label to the object's edge, not across the object
            start = _leader_end(box, anchor)
            vs, us = np.nonzero(labels == i)
            k = int(np.argmin((us - start[0]) ** 2 + (vs - start[1]) ** 2))
            cv2.line(out, start, (int(us[k]), int(vs[k])), mark_color(i), 1)
        x0, y0, x1, y1 = box
        cv2.rectangle(out, (x0, y0), (x1 - 1, y1 - 1), (0, 0, 0), -1)
        put_centered_text(out, str(i), c, scale, color=mark_color(i))
        occupied[max(0, y0):max(0, y1), max(0, x0):max(0, x1)] = True
    return out, positions
