"""Procedural objects built from MuJoCo primitives, emitted as MJCF fragments.

Everything a task puts in the world is a :class:`Body` tree. A body collects geoms, sites, joints and
child bodies and renders itself to MJCF with :meth:`Body.to_xml`. Naming convention (ground truth
relies on it, see ``TASK_AUTHORING.md``):

- the root body of an object is named after the object, e.g. ``cup``; its frame IS the object's
  canonical frame (origin at the bottom centre, +z up, +x towards a distinguished feature such as
  a handle or a spout);
- every geom, site, joint and child body of it is named ``<object>/<part>``; a child body's own
  parts are ``<object>/<child>/<part>``;
- a *site* is a named part frame (``cup/rim``, ``cup/handle``); ground truth reports the pose of
  every site whose name starts with ``<object>/``.

Concave shapes (cups, bins, drawers) are assembled from convex boxes standing on a base, because
MuJoCo collides convex hulls only. Walls stand on the base, not on the table: that keeps the
contact count (and the cost) low.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from omnimanip_cli.geometry.transforms import fmt, quat_from_matrix, rot_x, rot_y

Vec = Sequence[float] | np.ndarray

# Friction that lets the gripper pads hold objects without making them sticky on the table.
OBJECT_FRICTION = (1.0, 0.01, 0.0001)
# The gripper pads' stiff contact (robot.py), for parts the pads squeeze or that must not sink into
# each other: with MuJoCo's default solref the 40 N squeeze sank the pads 8 mm into a 16 mm bar.
STIFF_CONTACT: dict[str, object] = {"solref": "0.004 1", "solimp": "0.95 0.99 0.001"}

COLORS: dict[str, tuple[float, float, float, float]] = {
    "white": (0.92, 0.92, 0.90, 1.0),
    "red": (0.85, 0.12, 0.10, 1.0),
    "green": (0.15, 0.65, 0.25, 1.0),
    "blue": (0.15, 0.35, 0.85, 1.0),
    "yellow": (0.95, 0.80, 0.15, 1.0),
    "orange": (0.95, 0.50, 0.10, 1.0),
    "purple": (0.55, 0.25, 0.70, 1.0),
    "brown": (0.50, 0.32, 0.18, 1.0),
    "grey": (0.55, 0.55, 0.58, 1.0),
    "dark": (0.15, 0.15, 0.17, 1.0),
    "teal": (0.10, 0.60, 0.60, 1.0),
    "pink": (0.95, 0.55, 0.70, 1.0),
}


def quat_z(yaw: float) -> np.ndarray:
    """Quaternion (w x y z) of a rotation by ``yaw`` about +z."""
    return np.array([np.cos(yaw / 2.0), 0.0, 0.0, np.sin(yaw / 2.0)])


def quat_axis_to(axis: Literal["x", "y", "z"]) -> np.ndarray:
    """Quaternion that turns a primitive's local z axis (cylinder/capsule axis) onto ``axis``."""
    if axis == "z":
        return np.array([1.0, 0.0, 0.0, 0.0])
    if axis == "x":
        return quat_from_matrix(rot_y(np.pi / 2.0))
    return quat_from_matrix(rot_x(-np.pi / 2.0))


def _attrs(values: dict[str, object]) -> str:
    out = []
    for key, value in values.items():
        if value is None:
            continue
        if isinstance(value, (list, tuple, np.ndarray)):
            value = fmt(value)
        elif isinstance(value, bool):
            value = "true" if value else "false"
        elif isinstance(value, float):
            value = f"{value:.7g}"
        out.append(f'{key}="{value}"')
    return " ".join(out)


@dataclass
class Body:
    """One MJCF body with its geoms, sites, joints and child bodies.

    ``name`` is the full MuJoCo name (``cup`` for a root, ``cabinet/drawer`` for a child). Part
    names given to the methods are prefixed with ``name + "/"``. ``free=True`` gives the body a
    free joint named ``<name>/free`` (loose objects); leave it False for fixed or articulated bases.
    ``gravcomp=1`` cancels gravity on the body (a part that must not creep down its joint).

    A fixed root is welded to the world, where MuJoCo's parent-child contact filter does not apply;
    :meth:`contact_excludes` lists the pairs the world builder excludes instead (no task adds them).
    """

    name: str
    pos: Vec = (0.0, 0.0, 0.0)
    quat: Vec = (1.0, 0.0, 0.0, 0.0)
    free: bool = False
    gravcomp: float = 0.0
    object_name: str = ""  # the root's name; set by :meth:`child`, defaults to ``name``
    _elements: list[str] = field(default_factory=list, repr=False)
    _children: list[Body] = field(default_factory=list, repr=False)

    def __post_init__(self) -> None:
        if not self.object_name:
            self.object_name = self.name

    def part_name(self, part: str) -> str:
        return f"{self.name}/{part}"

    # -- geoms -----------------------------------------------------------------------------
    def geom(
        self,
        part: str,
        kind: Literal["box", "cylinder", "capsule", "sphere", "ellipsoid"],
        size: Vec,
        pos: Vec = (0.0, 0.0, 0.0),
        quat: Vec | None = None,
        rgba: Vec = COLORS["white"],
        *,
        density: float | None = None,
        mass: float | None = None,
        friction: Vec = OBJECT_FRICTION,
        condim: int = 4,
        collide: bool = True,
        **extra: object,
    ) -> str:
        """Add a geom; returns its full name. ``collide=False`` makes it visual only."""
        name = self.part_name(part)
        attrs: dict[str, object] = {
            "name": name,
            "type": kind,
            "size": list(size),
            "pos": list(pos),
            "quat": None if quat is None else list(quat),
            "rgba": list(rgba),
            "density": density,
            "mass": mass,
            "friction": list(friction),
            "condim": condim,
        }
        if not collide:
            attrs.update({"contype": 0, "conaffinity": 0, "group": 1, "mass": 0 if mass is None else mass})
            attrs.pop("density")
        attrs.update(extra)
        self._elements.append(f"<geom {_attrs(attrs)}/>")
        return name

    def box(self, part: str, half_extents: Vec, pos: Vec = (0, 0, 0), quat: Vec | None = None, **kw: object) -> str:
        return self.geom(part, "box", half_extents, pos, quat, **kw)  # type: ignore[arg-type]

    def cylinder(
        self, part: str, radius: float, half_length: float, pos: Vec = (0, 0, 0), quat: Vec | None = None, **kw: object
    ) -> str:
        """A cylinder along the local z axis (turn it with ``quat``, see :func:`quat_axis_to`)."""
        return self.geom(part, "cylinder", (radius, half_length), pos, quat, **kw)  # type: ignore[arg-type]

    def capsule(
        self, part: str, radius: float, half_length: float, pos: Vec = (0, 0, 0), quat: Vec | None = None, **kw: object
    ) -> str:
        """A capsule along local z; ``half_length`` excludes the hemispherical caps."""
        return self.geom(part, "capsule", (radius, half_length), pos, quat, **kw)  # type: ignore[arg-type]

    def sphere(self, part: str, radius: float, pos: Vec = (0, 0, 0), **kw: object) -> str:
        return self.geom(part, "sphere", (radius,), pos, **kw)  # type: ignore[arg-type]

    # -- frames, joints, children ----------------------------------------------------------
    def site(self, part: str, pos: Vec = (0, 0, 0), quat: Vec | None = None, size: float = 0.004) -> str:
        """A named part frame (ground truth); invisible in renders (group 4)."""
        name = self.part_name(part)
        attrs = {"name": name, "pos": list(pos), "quat": None if quat is None else list(quat),
                 "size": [size], "group": 4, "rgba": [1, 0, 1, 0.5]}
        self._elements.append(f"<site {_attrs(attrs)}/>")
        return name

    def joint(
        self,
        part: str,
        kind: Literal["hinge", "slide"],
        axis: Vec,
        range: tuple[float, float] | None = None,
        pos: Vec = (0, 0, 0),
        *,
        damping: float = 1.0,
        frictionloss: float = 0.0,
        stiffness: float = 0.0,
        springref: float = 0.0,
        armature: float = 0.01,
        object_joint: bool = False,
        **extra: object,
    ) -> str:
        """A hinge (radians) or slide (metres) joint of this body relative to its parent.

        Named ``<this body>/<part>``; with ``object_joint`` ``<object>/<part>`` instead, for the one
        joint that is the object's own articulation (``cabinet/drawer_slide``, ``laptop/hinge``).
        ``extra``: further MJCF joint attributes (``solreffriction="0.004 1"`` ...)."""
        name = f"{self.object_name}/{part}" if object_joint else self.part_name(part)
        attrs: dict[str, object] = {
            "name": name, "type": kind, "axis": list(axis), "pos": list(pos), "damping": damping,
            "frictionloss": frictionloss, "stiffness": stiffness, "springref": springref, "armature": armature,
        }
        if range is not None:
            attrs["limited"] = True
            attrs["range"] = list(range)
        attrs.update(extra)
        self._elements.append(f"<joint {_attrs(attrs)}/>")
        return name

    def child(self, part: str, pos: Vec = (0, 0, 0), quat: Vec = (1, 0, 0, 0), *, gravcomp: float = 0.0) -> Body:
        """A child body named ``<this>/<part>`` (articulated pieces: drawer, lid, button)."""
        body = Body(self.part_name(part), pos=pos, quat=quat, gravcomp=gravcomp, object_name=self.object_name)
        self._children.append(body)
        return body

    @property
    def moves(self) -> bool:
        """Whether the body has a joint of its own (free, or a hinge/slide, raw ones included)."""
        return self.free or any(e.startswith(("<joint", "<freejoint")) for e in self._elements)

    def contact_excludes(self) -> list[tuple[str, str]]:
        """(static body, moving child) pairs whose contacts MuJoCo does not filter but should.

        MuJoCo drops contacts between a body and its parent's weld group unless that group is
        welded to the world. The root of a fixed (non-free) object is, with every joint-less body
        below it (its static part); each moving child of the static part would otherwise collide
        with what it is set in (the drawer with its carcass, a button cap with its housing), so it
        is paired with every static body. Below a moving child MuJoCo filters by itself. Empty for
        free objects."""
        if self.free:
            return []
        static, moving, frontier = [], [], [self]
        while frontier:
            body = frontier.pop(0)
            static.append(body.name)
            for child in body._children:
                (moving if child.moves else frontier).append(child)
        return [(s, m.name) for m in moving for s in static]

    def raw(self, xml: str) -> None:
        """Escape hatch: an MJCF element placed verbatim inside this body."""
        self._elements.append(xml)

    def to_xml(self, indent: int = 2) -> str:
        pad = " " * indent
        attrs = {"name": self.name, "pos": list(self.pos), "quat": list(self.quat), "gravcomp": self.gravcomp or None}
        head = f'{pad}<body {_attrs(attrs)}>'
        lines = [head]
        if self.free:
            lines.append(f'{pad}  <freejoint name="{self.part_name("free")}"/>')
        lines += [f"{pad}  {e}" for e in self._elements]
        lines += [c.to_xml(indent + 2) for c in self._children]
        lines.append(f"{pad}</body>")
        return "\n".join(lines)


@dataclass
class SceneObject:
    """An object placed in a task scene.

    ``name``: unique, the word the instruction uses for task objects (``cup``, ``dish``) and a
    descriptive word for distractors (``block``, ``can_2``). ``role``: ``"task"`` or
    ``"distractor"``. ``kind``: what it is (``cup``, ``battery``). ``symmetry``: ``"none"``,
    ``"z"`` (any rotation about canonical z), ``"z2"`` (half turn about z) ...
    ``extents``: canonical-frame bounding box size (metres), reported as ground truth.
    """

    name: str
    role: Literal["task", "distractor"]
    kind: str
    body: Body
    extents: tuple[float, float, float]
    symmetry: str = "none"

    def __post_init__(self) -> None:
        if self.body.name != self.name:
            raise ValueError(f"object {self.name!r}: root body must carry the object's name, got {self.body.name!r}")


# --------------------------------------------------------------------------------------------
# Shape builders. Each adds geoms (and sites) to an existing body, in that body's frame.
# --------------------------------------------------------------------------------------------

def add_open_cylinder(
    body: Body,
    prefix: str,
    outer_radius: float,
    height: float,
    wall: float,
    base_thickness: float,
    rgba: Vec,
    *,
    n_walls: int = 14,
    z0: float = 0.0,
    density: float = 600.0,
) -> None:
    """A cup/vase/holder shape: a base disc and ``n_walls`` wall boxes standing on it.

    The boxes are tangent to a circle of ``outer_radius`` and overlap at the seams, so spheres and
    pens cannot slip through. Adds sites ``<prefix>rim`` (centre of the opening, z up) and
    ``<prefix>bottom`` (inner floor centre).
    """
    body.cylinder(f"{prefix}base", outer_radius, base_thickness / 2.0, (0, 0, z0 + base_thickness / 2.0),
                  rgba=rgba, density=density)
    wall_h = height - base_thickness
    half_width = outer_radius * np.tan(np.pi / n_walls) * 1.05
    r_mid = outer_radius - wall / 2.0
    for i in range(n_walls):
        theta = 2.0 * np.pi * i / n_walls
        pos = (r_mid * np.cos(theta), r_mid * np.sin(theta), z0 + base_thickness + wall_h / 2.0)
        body.box(f"{prefix}wall_{i}", (wall / 2.0, half_width, wall_h / 2.0), pos, quat_z(theta),
                 rgba=rgba, density=density)
    body.site(f"{prefix}rim", (0, 0, z0 + height))
    body.site(f"{prefix}bottom", (0, 0, z0 + base_thickness))


def add_open_box(
    body: Body,
    prefix: str,
    inner: tuple[float, float],
    height: float,
    wall: float,
    base_thickness: float,
    rgba: Vec,
    *,
    z0: float = 0.0,
    density: float = 500.0,
) -> None:
    """A bin/tray/drawer shape: a base plate and four walls on it. ``inner`` = (length x, width y).

    Adds sites ``<prefix>opening`` (top centre) and ``<prefix>bottom`` (inner floor centre).
    """
    lx, ly = inner[0] / 2.0, inner[1] / 2.0
    body.box(f"{prefix}base", (lx + wall, ly + wall, base_thickness / 2.0), (0, 0, z0 + base_thickness / 2.0),
             rgba=rgba, density=density)
    h = (height - base_thickness) / 2.0
    zc = z0 + base_thickness + h
    body.box(f"{prefix}wall_px", (wall / 2.0, ly + wall, h), (lx + wall / 2.0, 0, zc), rgba=rgba, density=density)
    body.box(f"{prefix}wall_nx", (wall / 2.0, ly + wall, h), (-lx - wall / 2.0, 0, zc), rgba=rgba, density=density)
    body.box(f"{prefix}wall_py", (lx, wall / 2.0, h), (0, ly + wall / 2.0, zc), rgba=rgba, density=density)
    body.box(f"{prefix}wall_ny", (lx, wall / 2.0, h), (0, -ly - wall / 2.0, zc), rgba=rgba, density=density)
    body.site(f"{prefix}opening", (0, 0, z0 + height))
    body.site(f"{prefix}bottom", (0, 0, z0 + base_thickness))


def add_loop_handle(
    body: Body,
    prefix: str,
    attach_x: float,
    z_low: float,
    z_high: float,
    reach: float,
    thickness: float,
    rgba: Vec,
    *,
    density: float = 600.0,
    contact: dict[str, object] | None = None,
) -> None:
    """A C-shaped handle on the +x side: two spokes from ``attach_x`` out by ``reach`` and a bar.

    Adds the site ``<prefix>handle`` at the middle of the vertical bar. ``contact``: geom contact
    attributes for its pieces, e.g. :data:`STIFF_CONTACT` for a handle the pads squeeze.
    """
    kw = contact or {}
    t = thickness / 2.0
    x_bar = attach_x + reach
    for tag, z in (("upper", z_high - t), ("lower", z_low + t)):
        body.box(f"{prefix}handle_{tag}", ((reach + t) / 2.0, t * 1.4, t),
                 ((attach_x + x_bar + t) / 2.0 - t / 2.0, 0, z), rgba=rgba, density=density, **kw)
    body.box(f"{prefix}handle_bar", (t, t * 1.4, (z_high - z_low) / 2.0), (x_bar, 0, (z_low + z_high) / 2.0),
             rgba=rgba, density=density, **kw)
    body.site(f"{prefix}handle", (x_bar, 0, (z_low + z_high) / 2.0))


def add_bar_handle(
    body: Body, part: str, pos: Vec, length: float, radius: float, standoff: float, axis: Literal["y", "z"],
    rgba: Vec, *, density: float = 800.0, contact: dict[str, object] | None = None,
) -> None:
    """A bar handle standing ``standoff`` in front (+x) of ``pos`` on two posts; site ``<part>``.

    Geoms ``<part>`` (the bar) and ``<part>_post_a`` / ``_post_b``. ``contact``: geom contact
    attributes for bar and posts, e.g. :data:`STIFF_CONTACT` for a bar the pads squeeze hard (with
    the defaults a 40 N grip sank the pads 8 mm into a 16 mm bar, which then stuck to a pad)."""
    kw = contact or {}
    p = np.asarray(pos, dtype=float)
    bar = p + np.array([standoff, 0.0, 0.0])
    body.capsule(part, radius, length / 2.0, bar, quat_axis_to(axis), rgba=rgba, density=density, **kw)
    offs = np.array([0.0, length / 2.0 - radius, 0.0]) if axis == "y" else np.array([0.0, 0.0, length / 2.0 - radius])
    for tag, sign in (("post_a", 1.0), ("post_b", -1.0)):
        body.box(f"{part}_{tag}", (standoff / 2.0, radius * 0.8, radius * 0.8),
                 p + sign * offs + [standoff / 2.0, 0, 0], rgba=rgba, density=density, **kw)
    body.site(part, bar)


def point_in_open_cylinder(
    T_container: np.ndarray, point: Vec, inner_radius: float, floor_z: float, rim_z: float, slack: float = 0.002,
) -> dict[str, float | bool]:
    """Whether ``point`` (world) lies inside an upright open cylinder (:func:`add_open_cylinder`).

    ``T_container``: the container's canonical frame (world pose); ``floor_z`` and ``rim_z``: heights
    of its inner floor and rim in that frame; ``slack`` forgives contact penetration below the floor.
    Returns ``inside`` with the point's ``radial`` distance from the axis, ``height`` in the frame
    and ``below_rim``."""
    local = np.linalg.inv(T_container) @ np.append(np.asarray(point, dtype=float), 1.0)
    radial = float(np.hypot(local[0], local[1]))
    height = float(local[2])
    inside = radial < inner_radius and floor_z - slack <= height < rim_z
    return {"inside": bool(inside), "radial": radial, "height": height, "below_rim": bool(height < rim_z)}


# --------------------------------------------------------------------------------------------
# Whole objects used by several tasks.
# --------------------------------------------------------------------------------------------

def cup(name: str, scale: float = 1.0, rgba: Vec = COLORS["white"], handle: bool = True) -> tuple[Body, dict]:
    """A cup: open cylinder (outer radius 3 cm, height 8 cm at scale 1) with a loop handle on +x.

    Sites: ``rim``, ``bottom``, ``handle``. Returns (body, dimensions dict).
    """
    r, h, wall, base = 0.030 * scale, 0.080 * scale, 0.005, 0.006
    body = Body(name, free=True)
    add_open_cylinder(body, "", r, h, wall, base, rgba, density=700.0)
    if handle:
        add_loop_handle(body, "", r - 0.002, 0.25 * h, 0.8 * h, 0.022 * scale, 0.008, rgba, density=700.0)
    return body, {"outer_radius": r, "height": h, "wall": wall, "base": base}


def dish(name: str, scale: float = 1.0, rgba: Vec = COLORS["blue"]) -> tuple[Body, dict]:
    """A dish: a thin disc (radius 8 cm at scale 1) with a low rim of boxes. Site ``top`` (surface)."""
    r, t, lip_h = 0.080 * scale, 0.010, 0.008
    body = Body(name, free=True)
    body.cylinder("plate", r, t / 2.0, (0, 0, t / 2.0), rgba=rgba, density=1200.0)
    n = 16
    for i in range(n):
        theta = 2.0 * np.pi * i / n
        body.box(f"lip_{i}", (0.003, r * np.tan(np.pi / n) * 1.05, lip_h / 2.0),
                 ((r - 0.003) * np.cos(theta), (r - 0.003) * np.sin(theta), t + lip_h / 2.0), quat_z(theta),
                 rgba=rgba, density=1200.0)
    body.site("top", (0, 0, t))
    return body, {"radius": r, "thickness": t, "lip_height": lip_h}


DISTRACTOR_KINDS = ("block", "can", "ball", "bottle", "bowl")


def distractor(kind: str, name: str, scale: float, rgba: Vec) -> tuple[Body, tuple[float, float, float], float]:
    """A distractor object; returns (body, canonical extents, footprint radius for layout)."""
    body = Body(name, free=True)
    if kind == "block":
        hx, hy, hz = 0.025 * scale, 0.02 * scale, 0.025 * scale
        body.box("body", (hx, hy, hz), (0, 0, hz), rgba=rgba, density=500.0)
        body.site("top", (0, 0, 2 * hz))
        return body, (2 * hx, 2 * hy, 2 * hz), float(np.hypot(hx, hy))
    if kind == "can":
        r, hz = 0.03 * scale, 0.05 * scale
        body.cylinder("body", r, hz, (0, 0, hz), rgba=rgba, density=400.0)
        body.site("top", (0, 0, 2 * hz))
        return body, (2 * r, 2 * r, 2 * hz), r
    if kind == "ball":
        r = 0.028 * scale
        # a flattened bottom keeps the ball from rolling away from its seeded place
        body.sphere("body", r, (0, 0, r), rgba=rgba, density=300.0)
        body.cylinder("foot", r * 0.5, 0.002, (0, 0, 0.002), rgba=rgba, density=300.0)
        body.site("top", (0, 0, 2 * r))
        return body, (2 * r, 2 * r, 2 * r), r
    if kind == "bottle":
        r, hz = 0.025 * scale, 0.06 * scale
        body.cylinder("body", r, hz, (0, 0, hz), rgba=rgba, density=400.0)
        body.cylinder("neck", r * 0.4, 0.02 * scale, (0, 0, 2 * hz + 0.02 * scale), rgba=rgba, density=400.0)
        body.site("top", (0, 0, 2 * hz + 0.04 * scale))
        return body, (2 * r, 2 * r, 2 * hz + 0.04 * scale), r
    if kind == "bowl":
        r, h = 0.05 * scale, 0.04 * scale
        add_open_cylinder(body, "", r, h, 0.005, 0.006, rgba, n_walls=12, density=500.0)
        return body, (2 * r, 2 * r, h), r
    raise ValueError(f"unknown distractor kind {kind!r}; known: {', '.join(DISTRACTOR_KINDS)}")
