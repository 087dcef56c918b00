"""Two chart kinds drawn with Pillow (matplotlib is not a dependency): grouped bars and lines, as PNG.

Bars: categories along x, one bar per series in each group, optional reference ticks (e.g. the paper's
number per category) drawn across the group. Lines: categorical x values, one polyline per series, some
dashed. Values are None where a series has no point; the y axis runs from 0 to ``ymax``.
"""

from __future__ import annotations

from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

PALETTE = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189), (140, 86, 75),
           (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207)]
WIDTH, HEIGHT = 1100, 600
LEFT, RIGHT, TOP, BOTTOM = 80, 300, 50, 120
AXIS, GRID, TEXT = (60, 60, 60), (225, 225, 225), (20, 20, 20)
Values = list[float | None]


def _font(size: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow without FreeType: the fixed bitmap font
        return ImageFont.load_default()


class _Canvas:
    def __init__(self, title: str, ylabel: str, ymax: float) -> None:
        self.image = Image.new("RGB", (WIDTH, HEIGHT), "white")
        self.draw = ImageDraw.Draw(self.image)
        self.ymax = ymax if ymax > 0 else 1.0
        self.x0, self.x1 = LEFT, WIDTH - RIGHT
        self.y0, self.y1 = HEIGHT - BOTTOM, TOP  # y0: the zero line (pixels grow downwards)
        self.small, self.normal = _font(13), _font(16)
        self.draw.text((WIDTH // 2, 12), title, fill=TEXT, font=self.normal, anchor="mt")
        for i in range(6):
            v = self.ymax * i / 5
            y = self.y(v)
            self.draw.line([(self.x0, y), (self.x1, y)], fill=GRID)
            self.draw.text((self.x0 - 6, y), f"{v:g}", fill=TEXT, font=self.small, anchor="rm")
        self.draw.line([(self.x0, self.y0), (self.x1, self.y0)], fill=AXIS, width=2)
        self.draw.line([(self.x0, self.y0), (self.x0, self.y1)], fill=AXIS, width=2)
        label = Image.new("RGBA", (int(self.draw.textlength(ylabel, font=self.small)) + 4, 18), (255, 255, 255, 0))
        ImageDraw.Draw(label).text((2, 1), ylabel, fill=TEXT, font=self.small)
        rotated = label.rotate(90, expand=True)
        self.image.paste(rotated, (10, (self.y0 + self.y1 - rotated.height) // 2), rotated)

    def y(self, v: float) -> float:
        return self.y0 - (self.y0 - self.y1) * min(max(v, 0.0), self.ymax) / self.ymax

    def xlabel(self, x: float, text: str) -> None:
        label = Image.new("RGBA", (int(self.draw.textlength(text, font=self.small)) + 4, 18), (255, 255, 255, 0))
        ImageDraw.Draw(label).text((2, 1), text, fill=TEXT, font=self.small)
        rotated = label.rotate(35, expand=True)
        self.image.paste(rotated, (int(x - rotated.width), self.y0 + 6), rotated)

    def legend(self, entries: list[tuple[str, tuple[int, int, int], bool]]) -> None:
        x, y = self.x1 + 20, self.y1
        for name, color, dashed in entries:
            if dashed:
                for k in range(0, 24, 8):
                    self.draw.line([(x + k, y + 7), (x + k + 4, y + 7)], fill=color, width=3)
            else:
                self.draw.rectangle([x, y + 1, x + 22, y + 13], fill=color)
            self.draw.text((x + 30, y), name[:40], fill=TEXT, font=self.small)
            y += 22

    def save(self, path: Path) -> Path:
        path.parent.mkdir(parents=True, exist_ok=True)
        self.image.save(path, format="PNG")
        return path


def bar_chart(path: Path, title: str, categories: list[str], series: dict[str, Values], ylabel: str,
              ymax: float = 100.0, reference: tuple[str, Values] | None = None) -> Path:
    c = _Canvas(title, ylabel, ymax)
    n = max(1, len(series))
    slot = (c.x1 - c.x0) / max(1, len(categories))
    bar = slot * 0.8 / n
    for i, cat in enumerate(categories):
        left = c.x0 + i * slot + slot * 0.1
        for j, values in enumerate(series.values()):
            v = values[i]
            if v is None:
                continue
            color = PALETTE[j % len(PALETTE)]
            top = min(c.y(v), c.y0 - 2)  # a zero still shows as a sliver: measured, not missing
            c.draw.rectangle([left + j * bar, top, left + (j + 1) * bar - 2, c.y0 - 1], fill=color)
        if reference is not None and reference[1][i] is not None:
            y = c.y(reference[1][i])  # type: ignore[arg-type]
            c.draw.line([(left - 2, y), (left + n * bar, y)], fill=(0, 0, 0), width=3)
        c.xlabel(left + slot * 0.45, cat)
    entries = [(name, PALETTE[j % len(PALETTE)], False) for j, name in enumerate(series)]
    if reference is not None:
        entries.append((reference[0], (0, 0, 0), True))
    c.legend(entries)
    return c.save(path)


def line_chart(path: Path, title: str, xlabels: list[str], series: dict[str, Values], ylabel: str,
               ymax: float = 100.0, dashed: frozenset[str] = frozenset()) -> Path:
    c = _Canvas(title, ylabel, ymax)
    step = (c.x1 - c.x0) / max(1, len(xlabels))
    xs = [c.x0 + step * (i + 0.5) for i in range(len(xlabels))]
    for x, label in zip(xs, xlabels):
        c.draw.line([(x, c.y0), (x, c.y0 + 5)], fill=AXIS, width=2)
        c.xlabel(x + 10, label)
    for j, (name, values) in enumerate(series.items()):
        color = PALETTE[j % len(PALETTE)]
        points = [(x, c.y(v)) for x, v in zip(xs, values) if v is not None]
        for a, b in zip(points, points[1:]):
            if name in dashed:
                _dashed(c.draw, a, b, color)
            else:
                c.draw.line([a, b], fill=color, width=3)
        for x, y in points:
            c.draw.ellipse([x - 4, y - 4, x + 4, y + 4], fill=color)
    c.legend([(name, PALETTE[j % len(PALETTE)], name in dashed) for j, name in enumerate(series)])
    return c.save(path)


def _dashed(draw: ImageDraw.ImageDraw, a: tuple[float, float], b: tuple[float, float],
            color: tuple[int, int, int], dash: float = 9.0) -> None:
    length = ((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2) ** 0.5
    steps = max(1, int(length / dash))
    for k in range(0, steps, 2):
        t0, t1 = k / steps, min(1.0, (k + 1) / steps)
        draw.line([(a[0] + (b[0] - a[0]) * t0, a[1] + (b[1] - a[1]) * t0),
                   (a[0] + (b[0] - a[0]) * t1, a[1] + (b[1] - a[1]) * t1)], fill=color, width=3)
