"""The support plane's colour, to tell an object's lowest readings from the table's.

A thin part lying on the table (a flower's stem, 8 mm thick) stands within the depth noise of it: most of
its readings fall under the height that separates objects from the table. Its colour still tells them
apart, where the table's own readings beside an object (flying pixels, noise) carry the table's colour.
The colour is compared as chromaticity (each channel over their sum), which shading leaves nearly as
it is. Grey readings never count as unlike the table: a shadow on it can read grey (in the simulator a
cabinet's shadow read 0.26, 0.26, 0.29), and so does the shaded foot of a white or grey object, which the
depth cannot tell from the table either.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MIN_SAMPLES = 50  # fewer table readings than this give no colour model (every reading counts as unlike it)


def chromaticity(colors: np.ndarray) -> np.ndarray:
    """(N, 2): red and green over the channels' sum (RGB in 0..1); black reads as grey."""
    c = np.asarray(colors, float).reshape(-1, 3)
    total = c.sum(axis=1, keepdims=True)
    out = np.full((len(c), 3), 1.0 / 3.0)
    ok = total[:, 0] > 1e-6
    out[ok] = c[ok] / total[ok]
    return out[:, :2]


@dataclass(frozen=True)
class TableColour:
    """The table's median chromaticity and how far a reading may lie from it and still be the table."""

    median: np.ndarray  # (2,)
    tolerance: float
    min_saturation: float  # chromaticity distance from grey below which a reading is grey

    @staticmethod
    def fit(colors: np.ndarray, sigmas: float, min_tolerance: float, min_saturation: float) -> TableColour | None:
        """From the readings on the plane: the tolerance is ``sigmas`` robust deviations (a textured table
        spreads wider), at least ``min_tolerance``. None with too few readings."""
        if len(colors) < MIN_SAMPLES:
            return None
        chroma = chromaticity(colors)
        median = np.median(chroma, axis=0)
        dist = np.linalg.norm(chroma - median, axis=1)
        sigma = 1.4826 * float(np.median(dist))
        return TableColour(median, max(sigmas * sigma, min_tolerance), min_saturation)

    def _distances(self, colors: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(N,) chromaticity distances of the readings to the table's median and to grey."""
        chroma = chromaticity(colors)
        return np.linalg.norm(chroma - self.median, axis=1), np.linalg.norm(chroma - 1.0 / 3.0, axis=1)

    def unlike(self, colors: np.ndarray) -> np.ndarray:
        """(N,) bool: readings of a colour that is neither the table's nor grey."""
        to_table, to_grey = self._distances(colors)
        return (to_grey > self.min_saturation) & (to_table > self.tolerance)

    def like(self, colors: np.ndarray) -> np.ndarray:
        """(N,) bool: readings of the table's colour: within the tolerance of its chromaticity and nearer it
        than grey (a white object's foot is no table reading beside a beige table)."""
        to_table, to_grey = self._distances(colors)
        return (to_table <= self.tolerance) & (to_table < to_grey)

    def raised(self, colors: np.ndarray, h: np.ndarray, low: float, high: float) -> np.ndarray:
        """(N,) bool: the readings between ``low`` (exclusive) and ``high`` above the plane of the table's colour:
        the table lifted by depth noise (correlated noise raises patches of it 6-8 mm), which joins no object."""
        sel = (h > low) & (h <= high)
        sel[sel] = self.like(colors[sel])
        return sel

    def joins(self, colors: np.ndarray, h: np.ndarray, low: float, high: float, excluded: np.ndarray) -> np.ndarray:
        """(N,) bool: the readings between ``low`` (exclusive) and ``high`` above the plane, not ``excluded``
        (far edges: a flying pixel's colour is a mix), whose colour is unlike the table's: those that join an
        object by colour where the depth cannot tell it from the table."""
        sel = (h > low) & (h <= high) & ~np.asarray(excluded, bool)
        sel[sel] = self.unlike(colors[sel])
        return sel
