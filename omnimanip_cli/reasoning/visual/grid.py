"""The labelled Cartesian grid of SCAFFOLD-style prompting, with an exact label <-> pixel mapping.

Columns are letters from the left (A, B, ..., Z, AA, ...), rows are numbers from the top (1, 2, ...);
cell "C4" is column 3, row 4. Cell edges are ``round(i * size / n)``, so cells tile the image exactly;
a cell's centre pixel is where its label is drawn, and ``label_at`` of that pixel gives the label back.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import cv2
import numpy as np

from omnimanip_cli.reasoning.visual._text import put_centered_text, text_scale_for

_LABEL = re.compile(r"^([A-Z]+)([1-9][0-9]*)$")


def column_letters(col: int) -> str:
    """0 -> A, 25 -> Z, 26 -> AA (spreadsheet style)."""
    out = ""
    col += 1
    while col:
        col, rem = divmod(col - 1, 26)
        out = chr(ord("A") + rem) + out
    return out


def column_index(letters: str) -> int:
    n = 0
    for ch in letters:
        n = n * 26 + (ord(ch) - ord("A") + 1)
    return n - 1


def parse_cell_label(label: str) -> tuple[int, int]:
    """'C4' -> (row 3, col 2), zero based; ValueError on anything else."""
    m = _LABEL.match(label.strip().upper())
    if m is None:
        raise ValueError(f"{label!r} is not a grid cell label (letters then a row number, e.g. 'C4')")
    return int(m.group(2)) - 1, column_index(m.group(1))


def cell_label_valid(label: str, rows: int, cols: int) -> bool:
    try:
        row, col = parse_cell_label(label)
    except ValueError:
        return False
    return 0 <= row < rows and 0 <= col < cols


@dataclass(frozen=True)
class CartesianGrid:
    width: int
    height: int
    rows: int
    cols: int

    def __post_init__(self) -> None:
        if self.rows < 1 or self.cols < 1 or self.rows > self.height or self.cols > self.width:
            raise ValueError(f"a {self.rows}x{self.cols} grid does not fit a {self.width}x{self.height} image")

    @classmethod
    def for_image(cls, image: np.ndarray, rows: int, cols: int | None = None) -> CartesianGrid:
        return cls(width=image.shape[1], height=image.shape[0], rows=rows, cols=rows if cols is None else cols)

    def col_edges(self) -> np.ndarray:
        return np.round(np.arange(self.cols + 1) * self.width / self.cols).astype(int)

    def row_edges(self) -> np.ndarray:
        return np.round(np.arange(self.rows + 1) * self.height / self.rows).astype(int)

    def label(self, row: int, col: int) -> str:
        if not (0 <= row < self.rows and 0 <= col < self.cols):
            raise ValueError(f"cell ({row}, {col}) is outside the {self.rows}x{self.cols} grid")
        return f"{column_letters(col)}{row + 1}"

    def labels(self) -> list[str]:
        return [self.label(r, c) for r in range(self.rows) for c in range(self.cols)]

    def cell_bounds(self, label: str) -> tuple[int, int, int, int]:
        """(u0, v0, u1, v1), u1 and v1 exclusive."""
        row, col = parse_cell_label(label)
        self.label(row, col)  # range check
        ce, re_ = self.col_edges(), self.row_edges()
        return int(ce[col]), int(re_[row]), int(ce[col + 1]), int(re_[row + 1])

    def cell_center(self, label: str) -> tuple[int, int]:
        """The pixel (u, v) at the cell's centre: where its label is drawn."""
        u0, v0, u1, v1 = self.cell_bounds(label)
        return (u0 + u1 - 1) // 2, (v0 + v1 - 1) // 2

    def label_at(self, u: float, v: float) -> str:
        """The label of the cell holding pixel (u, v)."""
        if not (0 <= u < self.width and 0 <= v < self.height):
            raise ValueError(f"pixel ({u}, {v}) is outside the {self.width}x{self.height} image")
        col = int(np.searchsorted(self.col_edges(), u, side="right")) - 1
        row = int(np.searchsorted(self.row_edges(), v, side="right")) - 1
        return self.label(row, col)

    def draw(self, image: np.ndarray, line_color: tuple[int, int, int] = (255, 255, 255),
             alpha: float = 0.5) -> np.ndarray:
        """A copy of ``image`` with the grid lines blended in and every cell's label at its centre."""
        if image.shape[:2] != (self.height, self.width):
            raise ValueError(f"image is {image.shape[1]}x{image.shape[0]}, grid is {self.width}x{self.height}")
        lines = image.copy()
        for u in self.col_edges()[1:-1]:
            cv2.line(lines, (int(u), 0), (int(u), self.height - 1), line_color, 1)
        for v in self.row_edges()[1:-1]:
            cv2.line(lines, (0, int(v)), (self.width - 1, int(v)), line_color, 1)
        out = cv2.addWeighted(lines, alpha, image, 1.0 - alpha, 0.0)
        # labels about a third of a cell tall, narrowed when the longest would not fit in 60 % of its width
        longest = self.label(self.rows - 1, self.cols - 1)
        scale = text_scale_for(0.3 * self.height / self.rows, longest)
        width_px = cv2.getTextSize(longest, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)[0][0]
        scale *= min(1.0, 0.6 * (self.width / self.cols) / max(width_px, 1))
        for label in self.labels():
            put_centered_text(out, label, self.cell_center(label), scale)
        return out
