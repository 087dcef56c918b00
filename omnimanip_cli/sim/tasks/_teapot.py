"""The teapot shared by ``pour_tea`` and ``fit_lid``, and the lid that fits it.

Canonical frame of the teapot: origin at the bottom centre, +z up, **+x towards the handle**
(the core's ``add_loop_handle`` builds on +x); the spout points along -x.

Shape, all convex pieces standing on a base disc:
- a ring of ``N_WALLS`` wall boxes; the three boxes facing the spout (-x) stop at ``window_z``,
  leaving a window into the spout;
- a shoulder: an annulus of boxes on top of the walls whose inner edge (a 16-gon of inradius
  ``opening_radius``) is the opening; the lid rests on it;
- a spout: a square tube (floor, roof, two sides) rising at ``SPOUT_ANGLE`` from the window. Its
  roof continues the shoulder's underside, so balls pressed against the ceiling of a tilted pot
  slide straight into the spout instead of being caught in a corner;
- a C handle on +x.

Sites (``<name>/<part>``): ``rim`` (centre of the opening, top of the shoulder, z = opening axis),
``bottom`` (inner floor centre), ``spout`` (centre of the spout's mouth, x along the pouring
direction), ``handle`` (middle of the handle bar), ``handle_grip`` (the bar below the upper spoke,
where the pour_tea oracle holds it), and ``lid`` (top of the fixed lid's knob) when
built with its lid.

The loose lid's canonical frame: origin at the bottom centre of its plug, +z up (symmetric about
z). Sites ``knob`` (top of the knob) and ``seat`` (underside of the disc, what rests on the rim).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from omnimanip_cli.geometry.transforms import quat_from_matrix, rot_y
from omnimanip_cli.sim.objects import Body, Vec, add_loop_handle, quat_z

N_WALLS = 16
SPOUT_ANGLE = np.radians(35.0)  # rise of the spout above horizontal
SPOUT_BORE = 0.036  # square inner size: twice the 9 mm tea ball plus play, not scaled
PLATE = 0.006  # spout plate thickness
WINDOW_HALF_ANGLE = np.radians(25.0)  # wall boxes within this of -x stop at the window
TEAPOT_DENSITY = 500.0  # thin glazed ware: 0.2-0.35 kg, what the pads hold by the handle
# Slippery glaze: contact friction is the larger of the two geoms', so the tea balls (0.4, SIM-NOTES)
# roll off the walls instead of jamming against them, while the gripper pads (1.5) still hold.
GLAZE_FRICTION = (0.4, 0.005, 0.0001)
_GLAZE: dict = {"density": TEAPOT_DENSITY, "friction": GLAZE_FRICTION}
LID_CLEARANCE = 0.003  # radial play of the lid's plug in the opening: it centres the lid to 3 mm
LID_LIP = 0.012  # how far the lid disc overhangs the opening


@dataclass(frozen=True)
class TeapotDims:
    """Dimensions of one teapot (metres); ``to_params`` goes into scene.json."""

    scale: float
    radius: float  # outer radius of the body
    height: float  # base to top of the shoulder (the rim)
    wall: float
    base: float
    shoulder: float  # thickness of the shoulder annulus
    opening_radius: float  # inradius of the opening polygon
    window_z: float  # top of the walls under the spout window
    spout_length: float
    handle_reach: float
    handle_thickness: float
    handle_low: float
    handle_high: float

    @property
    def inner_radius(self) -> float:
        return self.radius - self.wall

    @property
    def handle_x(self) -> float:
        """x of the handle bar's centre line."""
        return self.radius - 0.002 + self.handle_reach

    @property
    def handle_grip(self) -> np.ndarray:
        """Where the pads hold the handle: the bar just below the upper spoke, so that the pads
        clamp bar and spoke together (a wider patch resists the pot turning in the hand)."""
        return np.array([self.handle_x, 0.0, self.handle_high - 2.0 * self.handle_thickness])

    def to_params(self) -> dict[str, float]:
        return {k: float(v) for k, v in asdict(self).items()}


def teapot_dims(scale: float) -> TeapotDims:
    """A teapot 10 cm across and 10 cm tall at scale 1; the spout bore stays fixed (the tea does)."""
    radius, height = 0.05 * scale, 0.10 * scale
    wall, base, shoulder = 0.008, 0.010, 0.008
    # the spout's roof meets the inner wall at the shoulder's underside; its floor meets it at window_z
    window_z = height - shoulder - SPOUT_BORE / np.cos(SPOUT_ANGLE)
    return TeapotDims(
        scale=scale, radius=radius, height=height, wall=wall, base=base, shoulder=shoulder,
        opening_radius=0.6 * radius, window_z=float(window_z), spout_length=0.055,
        handle_reach=0.035, handle_thickness=0.014, handle_low=0.25 * height, handle_high=0.85 * height,
    )


def _spout_frame(d: TeapotDims) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(roof line origin, axis along the spout, normal towards the roof) in the teapot frame."""
    axis = np.array([-np.cos(SPOUT_ANGLE), 0.0, np.sin(SPOUT_ANGLE)])
    normal = np.array([np.sin(SPOUT_ANGLE), 0.0, np.cos(SPOUT_ANGLE)])  # perpendicular, pointing up
    roof_origin = np.array([-d.inner_radius, 0.0, d.height - d.shoulder])
    return roof_origin, axis, normal


def spout_mouth(d: TeapotDims) -> np.ndarray:
    """Centre of the spout's mouth (teapot frame)."""
    origin, axis, normal = _spout_frame(d)
    return origin + axis * d.spout_length - normal * SPOUT_BORE / 2.0


def _add_spout(body: Body, d: TeapotDims, rgba: Vec) -> None:
    origin, axis, normal = _spout_frame(d)
    quat = quat_from_matrix(rot_y(np.pi + SPOUT_ANGLE))  # box x along the spout axis, z along -normal
    # the floor line meets the inner wall BORE * tan(angle) before the roof line does. The floor
    # starts flush with the wall (reaching inside, its underside would trap balls against the wall
    # below it); the sides reach 1 cm into the pot to close their seams with the wall
    floor_start = -SPOUT_BORE * np.tan(SPOUT_ANGLE)
    side_start = floor_start - 0.010
    half_side = SPOUT_BORE / 2.0 + PLATE

    def plate(part: str, s0: float, offset: np.ndarray, half: tuple[float, float, float]) -> None:
        centre = origin + axis * (s0 + d.spout_length) / 2.0 + offset
        body.box(part, half, centre, quat, rgba=rgba, **_GLAZE)

    plate("spout_roof", 0.0, normal * PLATE / 2.0, (d.spout_length / 2.0, half_side, PLATE / 2.0))
    plate("spout_floor", floor_start, -normal * (SPOUT_BORE + PLATE / 2.0),
          ((d.spout_length - floor_start) / 2.0, half_side, PLATE / 2.0))
    for tag, sign in (("left", 1.0), ("right", -1.0)):
        offset = -normal * SPOUT_BORE / 2.0 + np.array([0.0, sign * (SPOUT_BORE + PLATE) / 2.0, 0.0])
        plate(f"spout_{tag}", side_start, offset,
              ((d.spout_length - side_start) / 2.0, PLATE / 2.0, SPOUT_BORE / 2.0 + PLATE))
    body.site("spout", spout_mouth(d), quat)  # site x = the pouring direction


def _add_shell(body: Body, d: TeapotDims, rgba: Vec) -> None:
    """Base, walls with the spout window, shoulder annulus."""
    body.cylinder("base", d.radius, d.base / 2.0, (0, 0, d.base / 2.0), rgba=rgba, **_GLAZE)
    half_width = d.radius * np.tan(np.pi / N_WALLS) * 1.05
    r_wall = d.radius - d.wall / 2.0
    wall_top = d.height - d.shoulder
    for i in range(N_WALLS):
        theta = 2.0 * np.pi * i / N_WALLS
        under_window = abs(np.angle(np.exp(1j * (theta - np.pi)))) <= WINDOW_HALF_ANGLE
        top = d.window_z if under_window else wall_top
        half_h = (top - d.base) / 2.0
        body.box(f"wall_{i}", (d.wall / 2.0, half_width, half_h),
                 (r_wall * np.cos(theta), r_wall * np.sin(theta), d.base + half_h), quat_z(theta),
                 rgba=rgba, **_GLAZE)
    radial = d.radius - d.opening_radius
    r_shoulder = (d.radius + d.opening_radius) / 2.0
    for i in range(N_WALLS):
        theta = 2.0 * np.pi * i / N_WALLS
        body.box(f"shoulder_{i}", (radial / 2.0, half_width, d.shoulder / 2.0),
                 (r_shoulder * np.cos(theta), r_shoulder * np.sin(theta), d.height - d.shoulder / 2.0),
                 quat_z(theta), rgba=rgba, **_GLAZE)


def lid_dims(d: TeapotDims) -> dict[str, float]:
    """The lid that fits teapot ``d``: plug in the opening, disc on the shoulder, knob on top."""
    return {
        "plug_radius": d.opening_radius - LID_CLEARANCE,
        "plug_depth": 0.008,
        "disc_radius": d.opening_radius + LID_LIP,
        "disc_thickness": 0.006,
        "knob_radius": 0.009,
        "knob_height": 0.026,
    }


def _add_lid_geoms(body: Body, prefix: str, lid: dict[str, float], z0: float, rgba: Vec, *, plug: bool,
                   **material: object) -> float:
    """Lid geoms with the disc's underside at ``z0``; returns the z of the knob top."""
    if plug:
        body.cylinder(f"{prefix}plug", lid["plug_radius"], lid["plug_depth"] / 2.0,
                      (0, 0, z0 - lid["plug_depth"] / 2.0), rgba=rgba, **material)
    body.cylinder(f"{prefix}disc", lid["disc_radius"], lid["disc_thickness"] / 2.0,
                  (0, 0, z0 + lid["disc_thickness"] / 2.0), rgba=rgba, **material)
    knob_z = z0 + lid["disc_thickness"]
    body.cylinder(f"{prefix}knob", lid["knob_radius"], lid["knob_height"] / 2.0,
                  (0, 0, knob_z + lid["knob_height"] / 2.0), rgba=rgba, **material)
    return knob_z + lid["knob_height"]


def teapot(name: str, d: TeapotDims, rgba: Vec, *, with_lid: bool) -> Body:
    """The teapot body (free). ``with_lid`` fixes a lid on the opening (pour_tea); without it the
    opening is free for the loose lid (fit_lid)."""
    body = Body(name, free=True)
    _add_shell(body, d, rgba)
    _add_spout(body, d, rgba)
    add_loop_handle(body, "", d.radius - 0.002, d.handle_low, d.handle_high, d.handle_reach, d.handle_thickness,
                    rgba, density=TEAPOT_DENSITY)
    body.site("handle_grip", d.handle_grip)
    body.site("rim", (0, 0, d.height))
    body.site("bottom", (0, 0, d.base))
    if with_lid:
        top = _add_lid_geoms(body, "lid_", lid_dims(d), d.height, rgba, plug=False, **_GLAZE)
        body.site("lid", (0, 0, top))
    return body


def teapot_extents(d: TeapotDims) -> tuple[float, float, float]:
    """Canonical bounding box size: spout mouth to handle bar, body width, height to the rim."""
    mouth = spout_mouth(d)
    x_min = mouth[0] - SPOUT_BORE / 2.0
    x_max = d.handle_x + d.handle_thickness / 2.0
    return (float(x_max - x_min), 2.0 * d.radius, float(max(d.height, mouth[2] + SPOUT_BORE)))


def teapot_footprint(d: TeapotDims) -> float:
    """Radius of a disc around the origin covering the teapot from above (for the layout)."""
    return float(max(-spout_mouth(d)[0] + SPOUT_BORE / 2.0, d.handle_x + d.handle_thickness / 2.0))


def loose_lid(name: str, d: TeapotDims, rgba: Vec) -> tuple[Body, dict[str, float]]:
    """The loose lid of teapot ``d`` (free body, canonical origin at the plug's bottom centre)."""
    lid = lid_dims(d)
    body = Body(name, free=True)
    seat = lid["plug_depth"]
    top = _add_lid_geoms(body, "", lid, seat, rgba, plug=True, density=900.0)
    body.site("seat", (0, 0, seat))
    body.site("knob", (0, 0, top))
    lid["height"] = top
    return body, lid
