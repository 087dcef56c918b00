"""Interaction point candidates of one object, computed on its canonical mesh (paper 3.2, geometric side).

Every candidate is a point in the object's canonical frame (z up from the support plane, origin at the
bottom centre) with a kind, a descriptive name, tags and the geometric evidence behind it. The sign of
canonical +x is not trusted: ends are told apart by what the geometry shows (which end is thinner, which
side carries a thin part, which part rises), never by the axis sign.

Parts found:
- a protrusion: a thin part off the main body, seen from above (morphological opening of the footprint):
  a handle (a loop or a bar, not rising) or a spout (rising outwards, tip high);
- a top part: a narrower layer on top of the body (a lid, a knob, a button's cap);
- a panel: a tall thin plate above a low base (a laptop's lid), with its hinge line where it meets the base;
- the two ends of an elongated object (a pen, a stem, a hammer), thin and thick where they differ.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np
import trimesh
from scipy.spatial import cKDTree

from omnimanip_cli.geometry.errors import DegenerateGeometryError

SAMPLES = 5000
# a large object (a cabinet with its drawer out) gets more samples, at most this far apart: its top-view footprint
# is read off a grid of a few mm, where sparser samples leave holes the opening then eats (a drawer seen whole)
MAX_SAMPLE_SPACING = 0.007  # m
MAX_SAMPLES = 30000
ELONGATED = 2.2  # long / short footprint side from which an object is a stick with two ends
ELONGATED_FLAT = 1.8  # ... or from which a flat one is (height under FLAT x its short side)
FLAT = 0.4
ENDS_ALIKE = 1.3  # thickness ratio below which the two ends of a stick cannot be told apart
ENDS_AREA_ALIKE = 1.6  # ... and surface-area ratio (the samples near each end) below which neither can
TOP_BAND = 0.008  # m: the top surface of an object is this thick
MIN_PROTRUSION_AREA = 2.0e-4  # m^2 seen from above (2 cm^2)
DEBUG = False  # print each part found (development aid)


@dataclass
class PointCandidate:
    kind: str  # one of artifacts.models.PointKind
    name: str  # unique within the object: 'handle', 'tip_thin', 'rim_1', ...
    p: np.ndarray  # (3,) canonical frame
    why: str
    tags: frozenset[str] = frozenset()
    normal: np.ndarray | None = None  # outward direction at the point (canonical), where one is meaningful
    flagged: str | None = None


@dataclass
class Hinge:
    """A rotation axis estimated from the geometry (canonical frame) and the part's current opening angle."""

    origin: np.ndarray
    axis: np.ndarray
    opening_deg: float
    closing_sense: float  # +1 or -1: the sign of a rotation about ``axis`` that closes the part
    why: str


@dataclass
class ObjectParts:
    """Everything the candidates were computed from, kept for constraints (motions need normals and hinges)."""

    samples: np.ndarray
    extents: np.ndarray
    candidates: list[PointCandidate] = field(default_factory=list)
    long_axis: np.ndarray | None = None  # canonical unit vector along a stick, from the thin to the thick end
    front: np.ndarray | None = None  # outward normal of the side that carries a handle (canonical)
    front_depth: float | None = None  # the body's depth along ``front``, m
    protrusion_depth: float | None = None  # how far a part sticks out ahead of the body's front face, m
    handle_reach: float | None = None  # how far the handle stands out of the body's front, m
    open_depth: float | None = None  # how far an open part behind the front (a drawer's inside, seen) reaches, m
    boxy: bool = False  # the body seen from above is a box (a cabinet), not round (a vessel)
    hinge: Hinge | None = None
    notes: list[str] = field(default_factory=list)

    def get(self, name: str) -> PointCandidate | None:
        return next((c for c in self.candidates if c.name == name), None)


def _grid(xy: np.ndarray, px: float, pad: int = 4) -> tuple[np.ndarray, np.ndarray]:
    lo = xy.min(axis=0) - pad * px
    ij = np.floor((xy - lo) / px).astype(int)
    shape = ij.max(axis=0) + pad + 1
    occ = np.zeros((int(shape[1]), int(shape[0])), np.uint8)
    occ[ij[:, 1], ij[:, 0]] = 1
    return occ, lo


def _fill(occ: np.ndarray) -> np.ndarray:
    """Close pinholes between samples and fill enclosed holes (seen from above, a cup is a disc)."""
    occ = cv2.morphologyEx(occ, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8))
    flood = occ.copy()
    h, w = occ.shape
    mask = np.zeros((h + 2, w + 2), np.uint8)
    cv2.floodFill(flood, mask, (0, 0), 1)
    return occ | (1 - flood)


def _disk(radius_px: int) -> np.ndarray:
    r = max(1, radius_px)
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))


def _pixels_of(xy: np.ndarray, lo: np.ndarray, px: float, shape: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    ij = np.floor((xy - lo) / px).astype(int)
    ij[:, 0] = np.clip(ij[:, 0], 0, shape[1] - 1)
    ij[:, 1] = np.clip(ij[:, 1], 0, shape[0] - 1)
    return ij[:, 1], ij[:, 0]


def _has_hole(points_2d: np.ndarray, px: float) -> bool:
    """Whether points in a plane enclose an empty region (a loop handle seen from the side)."""
    if len(points_2d) < 20:
        return False
    occ, _ = _grid(points_2d, px)
    occ = cv2.morphologyEx(occ, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8))
    flood = occ.copy()
    mask = np.zeros((occ.shape[0] + 2, occ.shape[1] + 2), np.uint8)
    cv2.floodFill(flood, mask, (0, 0), 1)
    holes = int((1 - flood).sum())
    return holes * px * px >= 4.0e-5  # 0.4 cm^2 of enclosed free space


def _band_centroid(s: np.ndarray, u: np.ndarray, width: float, sign: float) -> tuple[np.ndarray, np.ndarray]:
    """Samples within ``width`` of the extreme of s.u on the ``sign`` side, and their extreme point."""
    t = sign * (s @ u)
    band = s[t >= t.max() - width]
    tip = band.mean(axis=0)
    tip = tip + (t.max() - sign * (tip @ u)) * sign * u  # pushed out to the extreme along u
    return band, tip


def _spout_mouth(seen: np.ndarray, u2: np.ndarray, band: float = 0.012) -> np.ndarray:
    """Centre of a spout's mouth from the points of the spout (``u2``: horizontal, out of the body). A spout's
    end is cut across its rising bore, so its outer end has a low lip furthest out (the floor's) and a high
    one further in (the roof's): the mouth's centre lies halfway between them, and across halfway over the
    outer end's width. The low lip alone is half a bore off the stream's centre (pour_tea, a 3.6 cm bore: the
    lip 2.1-3.2 cm from the mouth's centre, on dev seeds 620-635)."""
    perp = np.array([-u2[1], u2[0]])
    t, w, z = seen[:, :2] @ u2, seen[:, :2] @ perp, seen[:, 2]
    low = int(np.argmax(t + 0.5 * z))   # furthest out, then low
    high = int(np.argmax(0.5 * t + z))  # highest, then out
    outer = t >= t.max() - band
    across = 0.5 * (float(w[outer].min()) + float(w[outer].max()))
    along = 0.5 * (float(t[low]) + float(t[high]))
    xy = along * u2 + across * perp
    return np.array([xy[0], xy[1], 0.5 * (float(z[low]) + float(z[high]))])


STICK_END_RADIUS = 0.01  # m: an observed point with STICK_END_NEIGHBOURS others this close is on the stick
STICK_END_NEIGHBOURS = 2  # (a stray reading, alone, does not lengthen a stick)
STICK_END_MIN_POINTS = 50


def _out_to_observed(tip: np.ndarray, observed: np.ndarray | None, axis: np.ndarray, sign: float) -> np.ndarray:
    """A stick's end pushed out along ``axis`` to where the cameras saw it end, when that lies beyond the mesh's
    end: a reconstruction may lose a thin stem's far end lying on the table, which the observed points keep.
    The end seen: the farthest observed point with STICK_END_NEIGHBOURS others within STICK_END_RADIUS. The
    end of a stem lying on the table stands within the depth noise of it and gives few readings (one per 4-6 mm
    over its last 2 cm): a percentile of all the points stopped 1-2 cm short there, and the insertion aimed
    that far off (insert_flower 10331, 631)."""
    if observed is None or len(observed) < STICK_END_MIN_POINTS:
        return tip
    along = sign * (observed @ axis)
    here = float(sign * (tip @ axis))
    beyond = np.flatnonzero(along > here - STICK_END_RADIUS)
    if not len(beyond):
        return tip
    tree = cKDTree(observed)
    counts = np.array([len(n) for n in tree.query_ball_point(observed[beyond], STICK_END_RADIUS)]) - 1
    supported = beyond[counts >= STICK_END_NEIGHBOURS]
    if not len(supported):
        return tip
    seen = float(along[supported].max())
    return tip + (seen - here) * sign * axis if seen > here else tip


def _stick(parts: ObjectParts, s: np.ndarray, axis: np.ndarray, observed: np.ndarray | None = None) -> None:
    """The two ends of an elongated object: thin and thick told apart by the cross-section near each end."""
    length = float(np.ptp(s @ axis))
    width = max(0.15 * length, 0.01)
    other = np.array([-axis[1], axis[0], 0.0])
    ends = []
    for sign in (1.0, -1.0):
        band, tip = _band_centroid(s, axis, width, sign)
        # robust spreads (a few stray samples of a noisy reconstruction must not make an end thick)
        spread = [float(np.subtract(*np.percentile(v, [90, 10]))) for v in (band @ other, band[:, 2])]
        height = float(np.percentile(band[:, 2], 95) - s[:, 2].min())  # above the table: a lying stick's head
        ends.append((sign, band, _out_to_observed(tip, observed, axis, sign), max(spread), height))
    (s1, b1, t1, th1, h1), (s2, b2, t2, th2, h2) = ends
    # three cues, most robust first: how high each end stands off the table, how thick its cross-section is,
    # how much surface it has (area sampling); a reconstruction may smear a thin stem sideways, not upwards
    cues = [("high", h1, h2, ENDS_ALIKE), ("thick", th1, th2, ENDS_ALIKE),
            ("surface", float(len(b1)), float(len(b2)), ENDS_AREA_ALIKE)]
    decided = next(((name, a, b) for name, a, b, limit in cues if max(a, b) / max(min(a, b), 1e-4) >= limit),
                   None)
    if decided is not None:
        name, a, b = decided
        thin, thick = (ends[0], ends[1]) if a < b else (ends[1], ends[0])
        unit = "cm" if name != "surface" else "samples"
        scale = 100.0 if name != "surface" else 1.0
        why = (f"stick {100 * length:.1f} cm long; its ends are {scale * min(a, b):.1f} and {scale * max(a, b):.1f} "
               f"{unit} {name}")
        parts.long_axis = thick[0] * axis
        parts.candidates.append(PointCandidate("tip", "tip_thin", thin[2], f"{why}: the thinner end",
                                               frozenset({"thin_end", "stick_end"}), -parts.long_axis))
        parts.candidates.append(PointCandidate("tip", "tip_thick", thick[2], f"{why}: the thicker end",
                                               frozenset({"thick_end", "stick_end", "head"}), parts.long_axis))
        face = thick[1].mean(axis=0)
        face[2] = float(s[:, 2].min())
        parts.candidates.append(PointCandidate("part", "head_bottom", face, f"{why}: the bottom face of the "
                                               "thicker end (a head's striking face)",
                                               frozenset({"head", "striking_face"}), np.array([0.0, 0.0, -1.0])))
        # the thin part's grasp point: a quarter of the way from where the thick end begins to the thin tip
        t = s @ parts.long_axis
        thin_v, thick_v = sorted((a, b))
        thick_start = float(t.max()) - _thick_extent(s, parts.long_axis, name, thin_v, thick_v)
        grip_t = thick_start - 0.25 * (thick_start - float(t.min()))
        near = s[np.abs(t - grip_t) < 0.01]
        grip = near.mean(axis=0) if len(near) else 0.5 * (thin[2] + thick[2])
        grip[2] = float(np.median(near[:, 2])) if len(near) else grip[2]
        where = "the mesh"
        if observed is not None and len(observed):
            # a thin part's mesh may be smeared wide; where the cameras saw it there is the part itself
            seen = observed[np.abs(observed @ parts.long_axis - grip_t) < 0.01]
            if len(seen) >= 8:
                grip = np.median(seen, axis=0)
                where = f"{len(seen)} observed points"
        parts.candidates.append(PointCandidate("handle", "handle", grip, f"{why}: on the thin part, a quarter of "
                                               f"its length from the thick end (from {where})",
                                               frozenset({"handle", "stick"})))
    else:
        why = (f"stick {100 * length:.1f} cm long; its ends look alike ({100 * th1:.1f} and {100 * th2:.1f} cm "
               f"thick, {100 * h1:.1f} and {100 * h2:.1f} cm high)")
        parts.long_axis = axis
        for name, tip in (("tip_a", t1), ("tip_b", t2)):
            parts.candidates.append(PointCandidate("tip", name, tip, why, frozenset({"stick_end", "ends_alike"}),
                                                   None, flagged="ends alike: either may be meant"))


def _thick_extent(s: np.ndarray, axis: np.ndarray, cue: str, thin_value: float, thick_value: float) -> float:
    """How far from the thick extreme the thick end runs: slices of the stick measured by the cue that told the
    ends apart (height off the table, cross-section, surface) until the measure drops below halfway."""
    t = s @ axis
    other = np.array([-axis[1], axis[0], 0.0])
    top, zmin = float(t.max()), float(s[:, 2].min())
    step = 0.005
    width = max(0.15 * float(np.ptp(t)), 0.01)  # the ends were measured over this band: compare like with like
    half = 0.5 * (thin_value + thick_value)
    depth = 0.02  # the first 2 cm are the end itself (rounded, sparse): the thick part runs at least so far
    below = 0
    while depth < np.ptp(t):
        sl = s[(t <= top - depth + step) & (t > top - depth)]
        if len(sl) >= 5:
            if cue == "high":
                value = float(np.percentile(sl[:, 2], 95) - zmin)
            elif cue == "thick":
                value = max(float(np.subtract(*np.percentile(v, [90, 10]))) for v in (sl @ other, sl[:, 2]))
            else:
                value = len(sl) * width / step
            below = below + 1 if value < half else 0
            if below == 2:  # two slices in a row: the thick part has ended, not a gap in the samples
                return depth - step
        depth += step
    return 0.5 * float(np.ptp(t))


def _clusters(points: np.ndarray, eps: float) -> list[np.ndarray]:
    """Index arrays of the eps-connected clusters of ``points``."""
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    if len(points) == 0:
        return []
    pairs = cKDTree(points).query_pairs(eps, output_type="ndarray")
    import scipy.sparse as sp

    graph = sp.coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(points), len(points)))
    n, labels = connected_components(graph, directed=False)
    return [np.flatnonzero(labels == k) for k in range(n)]


SIDE_DEG = 40.0  # clusters off the body within this azimuth of each other are one part (a spout seen in pieces)


def _side_groups(points: np.ndarray, center: np.ndarray) -> list[np.ndarray]:
    """Clusters of the off-body points, joined when they leave the body on the same side."""
    groups: list[tuple[np.ndarray, np.ndarray]] = []  # (indices, mean direction)
    for idx in sorted(_clusters(points, 0.012), key=len, reverse=True):
        if len(idx) < 5:
            continue
        d = points[idx, :2].mean(axis=0) - center
        n = np.linalg.norm(d)
        if n < 1e-6:
            continue
        d = d / n
        for k, (g, gd) in enumerate(groups):
            if float(d @ gd) >= np.cos(np.radians(SIDE_DEG)):
                merged = np.concatenate([g, idx])
                md = points[merged, :2].mean(axis=0) - center
                groups[k] = (merged, md / max(np.linalg.norm(md), 1e-9))
                break
        else:
            groups.append((idx, d))
    return [g for g, _ in groups]


SOLID_SHARE = 0.8  # a footprint whose opening before filling keeps this share of the filled one's is solid


def _body(s: np.ndarray, short: float, extents: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Which samples belong to the main body (not to a part narrower than it) and its centre, and the radius
    of the disc that told them apart: seen from above, a morphological opening with a disc a third of the
    body's width keeps the body and drops the parts (a handle, a spout, a bar)."""
    px = max(0.0025, float(max(extents[:2])) / 160.0)
    occ, lo = _grid(s[:, :2], px)
    radius = int(round(np.clip(0.3 * short, 0.01, 0.035) / px))
    solid = cv2.morphologyEx(cv2.morphologyEx(occ, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8)), cv2.MORPH_OPEN,
                             _disk(radius))
    occ = _fill(occ)
    body = cv2.morphologyEx(occ, cv2.MORPH_OPEN, _disk(radius))
    if solid.sum() >= SOLID_SHARE * body.sum() and _boxy(np.argwhere(solid > 0).astype(float))[0]:
        # a box seen solid from above: its body is what survives the opening before any hole is filled (a loop
        # handle's inside, filled, would stay on the body as a bump: a cabinet seen from above, close_drawer).
        # In practice this acts on the seen points (_handle_from_observed): a mesh's samples are too sparse
        body = _fill(solid)
    n, lab, stats, _ = cv2.connectedComponentsWithStats(body, connectivity=8)
    rows, cols = _pixels_of(s[:, :2], lo, px, occ.shape)
    if n <= 1:
        return np.ones(len(s), bool), s[:, :2].mean(axis=0), radius * px
    keep = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    on_body = lab[rows, cols] == keep
    center = s[on_body, :2].mean(axis=0)
    return on_body, center, radius * px


BOXY = 0.86  # a body whose footprint fills more of its minimum-area rectangle than this is a box (a disc: 0.79)


def _boxy(points_xy: np.ndarray) -> tuple[bool, np.ndarray | None]:
    """Whether the footprint is a box (filled rectangle), and its side directions when it is."""
    if len(points_xy) < 10:
        return False, None
    hull = cv2.convexHull(points_xy.astype(np.float32))
    (_, _), (w, h), angle = cv2.minAreaRect(points_xy.astype(np.float32))
    area = float(cv2.contourArea(hull))
    if w * h <= 0:
        return False, None
    a = np.radians(angle)
    sides = np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]])
    return area / (w * h) > BOXY, sides


def _in_rectangle(xy: np.ndarray, footprint_xy: np.ndarray, margin: float) -> np.ndarray:
    """Which of ``xy`` lie inside the minimum-area rectangle of ``footprint_xy`` (grown by ``margin``)."""
    (cx, cy), (w, h), angle = cv2.minAreaRect(footprint_xy.astype(np.float32))
    a = np.radians(angle)
    d = xy - np.array([cx, cy])
    u = d @ np.array([np.cos(a), np.sin(a)])
    v = d @ np.array([-np.sin(a), np.cos(a)])
    return (np.abs(u) <= w / 2 + margin) & (np.abs(v) <= h / 2 + margin)


def _snap_to_side(u: np.ndarray, sides: np.ndarray) -> np.ndarray:
    """The box side normal (of four) closest to horizontal direction ``u``: a handle's face is a box side."""
    options = [*sides, *(-sides)]
    best = max(options, key=lambda d: float(d @ u[:2]))
    return np.array([best[0], best[1], 0.0])


def _across_middle(points: np.ndarray, across: np.ndarray) -> np.ndarray:
    """The points' mean, moved across (horizontal unit ``across``) to the middle of their spread: a camera sees
    the near end of a wide bar densely and the far end sparsely, which pulls a plain mean toward the near end."""
    out = points.mean(axis=0)
    t = points[:, :2] @ across
    lo, hi = np.percentile(t, [5, 95])
    out[:2] += (0.5 * (lo + hi) - float(out[:2] @ across)) * across
    return out


def _index_of(items: list[PointCandidate], item: PointCandidate) -> int:
    return next(i for i, x in enumerate(items) if x is item)  # by identity: candidates hold arrays


def _protrusions(parts: ObjectParts, s: np.ndarray, short: float, observed: np.ndarray | None = None
                 ) -> np.ndarray:
    """Parts off the main body: handles (loops, bars) and spouts (rising outwards, tip high).

    Parts are found on the mesh; where a camera saw a part (observed points within 1 cm of it), its grasp point
    and tip come from those points: a completed mesh may put an unseen face where the part is. Returns which
    samples belong to the parts found (the body's own top, opening and cap are sought without them)."""
    in_part = np.zeros(len(s), bool)
    on_body, center, disc = _body(s, short, parts.extents)
    tree = None
    if observed is not None and len(observed) >= 30:
        from scipy.spatial import cKDTree

        tree = cKDTree(observed)
    body_pts = s[on_body]
    if len(body_pts) < 20:
        return in_part
    body_top = float(body_pts[:, 2].max())
    boxy, sides = _boxy(body_pts[:, :2])  # a box carries handles, never a spout (a vessel is round)
    parts.boxy = boxy
    if boxy:
        # the opening rounded off the box's corners: they are the box's, not parts (a long box's front corners lie
        # within SIDE_DEG of its handle and would join it)
        on_body |= _in_rectangle(s[:, :2], body_pts[:, :2], margin=0.002)
        body_pts = s[on_body]
    found: list[PointCandidate] = []
    outer_heights: list[float] = []  # each part's outer end: mean height
    tips: list[np.ndarray] = []
    grips: list[np.ndarray] = []
    bases: list[str] = []
    reach_of: list[float] = []
    reaches: dict[int, float] = {}
    off_body = np.flatnonzero(~on_body)
    for idx in _side_groups(s[~on_body], center):
        pts = s[~on_body][idx]
        if len(pts) < 15:
            continue
        u2 = pts[:, :2].mean(axis=0) - center
        if np.linalg.norm(u2) < 1e-6:
            continue
        u2 /= np.linalg.norm(u2)
        if boxy and sides is not None:
            u2 = _snap_to_side(u2, sides)[:2]  # a box's part sticks out of one side: measure along its normal
        u = np.array([u2[0], u2[1], 0.0])
        body_reach = float(np.max(body_pts[:, :2] @ u2))
        t = pts[:, :2] @ u2
        reach = float(t.max()) - body_reach
        if reach < max(0.015, 0.5 * disc):
            continue  # a corner the opening rounded off, or a sliver along the body's edge
        if float(np.ptp(pts[:, 2])) < 0.012 and float(pts[:, 2].max()) < 0.2 * body_top:
            continue  # a flat fringe at the foot (table points the reconstruction kept), not a part
        zspan = float(np.ptp(pts[:, 2]))
        body_height = float(np.ptp(body_pts[:, 2]))
        if zspan >= 0.9 * body_height and reach < min(0.04, 0.25 * zspan):
            continue  # a wall or edge the reconstruction bulged out the body's full height: no part
        in_part[off_body[idx]] = True
        # rising: the outer third of the part (away from the body) sits higher than its inner third
        t_lo, t_hi = np.percentile(t, [33, 67])
        rise = float(pts[t >= t_hi, 2].mean() - pts[t <= t_lo, 2].mean())
        side = np.stack([t, pts[:, 2]], axis=1)
        # the part seen from the side with the body wall it attaches to: a loop encloses free space
        wall = body_pts[np.abs(body_pts[:, :2] @ u2 - body_reach) < 0.01]
        side_all = np.concatenate([side, np.stack([wall[:, :2] @ u2, wall[:, 2]], axis=1)]) if len(wall) else side
        loop = _has_hole(side_all, 0.003)
        perp = np.array([-u2[1], u2[0]])
        width = float(np.ptp(pts[:, :2] @ perp))
        seen = pts
        if tree is not None:
            near = sorted({j for js in tree.query_ball_point(pts, 0.01) for j in js})
            obs = observed[near] if near else np.zeros((0, 3))
            obs = obs[obs[:, :2] @ u2 > body_reach + 0.005] if len(obs) else obs  # beyond the body, as the part
            if len(obs) >= 10:
                seen = obs
        ts = seen[:, :2] @ u2
        outer = seen[ts >= ts.max() - 0.012]
        tip_high = seen[np.argmax(ts + 0.5 * seen[:, 2])]
        if DEBUG:
            print(f"  component reach={reach:.3f} zspan={zspan:.3f} rise={rise:.3f} loop={loop} width={width:.3f} "
                  f"outer_z={float(outer[:, 2].mean()):.3f} outer_span={float(np.ptp(outer[:, 2])):.3f} "
                  f"zpct={np.round(np.percentile(pts[:, 2], [5, 50, 95]), 3)} "
                  f"tip={np.round(tip_high, 3)} body_top={body_top:.3f} n={len(pts)}")
        # the part's outer end: a spout's mouth is high and short, a handle's outer bar runs down its height
        outer_z, _outer_span = float(outer[:, 2].mean()), float(np.ptp(outer[:, 2]))
        outer_heights.append(outer_z)
        bases.append(f"a part {100 * reach:.1f} cm out of the body, {100 * zspan:.1f} cm tall, its outer end "
                     f"{100 * outer_z:.1f} cm high")
        middle = _across_middle(outer, perp)
        grip = middle.copy()
        if not boxy:
            # a vessel's handle is seen mostly from above (its upper spoke): grasp its outer bar a little above halfway
            grip[2] = _handle_grip_height(pts, t, floor=float(s[:, 2].min()), top=float(s[:, 2].max()))
        grips.append(grip)
        reach_of.append(reach)
        tips.append(_spout_mouth(seen, u2))
        if (not boxy and rise > max(0.02, 0.25 * zspan) and not loop
                and float(tip_high[2]) > 0.5 * body_top):
            why = (f"a part sticking {100 * reach:.1f} cm out of the body, rising outwards ({100 * rise:.1f} cm), "
                   f"its tip {100 * tip_high[2]:.1f} cm high: a spout (the point: its mouth's centre)")
            found.append(PointCandidate("tip", "spout_tip", tips[-1], why, frozenset({"spout", "protrusion"}), u))
        else:
            shape = "a loop" if loop else "a bar"
            why = (f"a part {100 * reach:.1f} cm out of the body, {100 * zspan:.1f} cm tall, {shape}, "
                   f"not rising outwards ({100 * rise:.1f} cm): a handle")
            found.append(PointCandidate("handle", "handle", middle, why,
                                        frozenset({"handle", "protrusion", "loop" if loop else "bar"}), u))
            reaches[len(found) - 1] = reach
    # two parts on opposite sides of a body (a teapot): the one whose outer end sits higher is the spout (its
    # mouth is high up), the other the handle. With more parts found (a bulge of the reconstruction beside the
    # spout, pour_tea 10087), the opposite pair reaching furthest out is read so
    pair = _opposite_pair(found, reach_of) if not boxy else None  # vessels are round; a box's parts are handles
    if pair is not None:
        i, j = pair
        zi, zj = outer_heights[i], outer_heights[j]
        if abs(zi - zj) >= 0.005:
            spout, handle_i = (i, j) if zi > zj else (j, i)
            # (no loop test here: a square spout seen from the side encloses its bore)
            if spout >= 0:
                for k, kind in ((spout, "spout"), (handle_i, "handle")):
                    c = found[k]
                    side = "higher" if kind == "spout" else "lower"
                    why = (f"{bases[k]}; of the two parts on opposite sides of the body its outer end is {side}: "
                           f"a {kind}")
                    if kind == "spout":
                        found[k] = PointCandidate("tip", "spout_tip", tips[k], why, frozenset({"spout", "protrusion"}),
                                                  c.normal)
                    else:
                        found[k] = PointCandidate("handle", "handle", grips[k], why,
                                                  frozenset({"handle", "protrusion", "bar"}), c.normal)
                        reaches[k] = reach_of[k]
    # the part reaching furthest out keeps the plain name
    for kind_name in ("handle", "spout_tip"):
        same = [c for c in found if c.name == kind_name]
        same.sort(key=lambda c: -reach_of[_index_of(found, c)])
        for i, c in enumerate(same[1:], start=2):
            c.name = f"{kind_name}_{i}"
    parts.candidates.extend(found)
    if not found:
        in_part[:] = False
    handle = next((c for c in found if c.name == "handle"), None)
    if handle is not None:
        front = handle.normal  # on a box already a side's normal (the part's direction was snapped to it)
        assert front is not None
        t = body_pts @ front
        face_pts = body_pts[t >= t.max() - 0.01]
        face = face_pts.mean(axis=0)
        face[2] = float(handle.p[2])
        parts.front = front
        parts.front_depth = float(np.ptp(t))
        parts.handle_reach = reaches.get(_index_of(found, handle), reach_of[_index_of(found, handle)])
        parts.protrusion_depth = _protrusion_depth(body_pts, front)
        parts.candidates.append(PointCandidate(
            "front_face", "front_face", face, f"the body's face on the side that carries the handle "
            f"({100 * parts.front_depth:.1f} cm deep along it)", frozenset({"front"}), front))
    return in_part


def _protrusion_depth(body_pts: np.ndarray, front: np.ndarray) -> float:
    """How far a lower part (an open drawer) sticks out ahead of the body's full-height front: scanning from
    the back towards the front, the body ends where its top drops by more than 15 percent of its height."""
    t = body_pts @ front
    top = float(body_pts[:, 2].max())
    lo, hi = float(t.min()), float(t.max())
    step = 0.005
    edges = np.arange(lo, hi + step, step)
    full_front = lo
    for a in edges:
        sl = body_pts[(t >= a) & (t < a + step)]
        if len(sl) >= 3 and float(sl[:, 2].max()) >= 0.85 * top:
            full_front = a + step
    return max(0.0, hi - full_front)


OPEN_LOW = 0.8  # of the top's height: a slice whose seen surface lies mostly lower is open (a drawer's floor)
OPEN_MIN = 0.03  # m: a shorter low run is a groove or noise, not an open drawer
# m: slices allowed between the front and the open run: the front plate, seen at a slant, and the floor just behind
# it, hidden by the plate from a camera above the front (about half the plate's height at 65 degrees)
FRONT_PLATE_MAX = 0.06
BAR_BAND = 0.012  # m: the outermost seen points within this of the furthest are the handle's bar
BAR_CLEAR = 0.03  # m: beside the bar by this much: clear of its ends and posts, on the plate


def _plate_front(observed: np.ndarray, front: np.ndarray, face_t: float) -> float:
    """Where the front plate carrying the handle is, along ``front``: the outer end (95th percentile) of the
    furthest dense 1 cm slice of the seen points beside the bar (the outermost band), when the plate reaches out
    past the body's face (a drawer far out whose plate the opening cut off the body); ``face_t`` otherwise."""
    t = observed @ front
    across = np.array([-front[1], front[0], 0.0])
    lat = observed @ across
    bar = lat[t >= t.max() - BAR_BAND]
    lo, hi = np.percentile(bar, [5, 95])
    beside = (np.abs(lat - 0.5 * (lo + hi)) > 0.5 * (hi - lo) + BAR_CLEAR) & (t > face_t - 0.01)
    if beside.sum() < 20:
        return face_t
    # the plate's face, seen head-on, is the densest slice from the face's own outwards; sparse points further out
    # are noise, or the bar's posts
    edges = np.arange(face_t - 0.01, float(t[beside].max()) + 0.01, 0.01)
    if len(edges) < 2:
        return face_t
    counts, _ = np.histogram(t[beside], bins=edges)
    k = int(np.flatnonzero(counts >= 0.5 * counts.max())[-1])
    tb = t[beside]
    in_bin = tb[(tb >= edges[k]) & (tb <= edges[k + 1])]
    return max(face_t, float(np.percentile(in_bin, 95)))


def _open_depth(observed: np.ndarray, front: np.ndarray, face_t: float, step: float = 0.01) -> float | None:
    """How far an open part reaches back from the front plate: seen from above, an open drawer shows its floor
    between its front plate and the carcass top (the mesh cannot tell: a drawer's walls are as high as the carcass).
    The seen points in 1 cm slices from the plate backwards (``_plate_front``: the body's front face, or further
    out): the first run of at least ``OPEN_MIN`` of slices whose median height is under ``OPEN_LOW`` of the top,
    beginning within ``FRONT_PLATE_MAX`` of the plate; None without one, or when it reaches the back (an open
    box, not a drawer)."""
    t = observed @ front
    top = float(np.percentile(observed[:, 2], 98))
    if top <= 0:
        return None
    a = _plate_front(observed, front, face_t)
    low: list[bool] = []
    while a - step >= float(t.min()):
        sl = observed[(t >= a - step) & (t < a)]
        low.append(len(sl) >= 5 and float(np.median(sl[:, 2])) < OPEN_LOW * top)
        a -= step
    need = int(round(OPEN_MIN / step))
    k = 0
    while k < len(low) and k * step <= FRONT_PLATE_MAX:
        if not low[k]:
            k += 1
            continue
        end = k
        while end < len(low) and low[end]:
            end += 1
        if end - k >= need:
            return None if end == len(low) else float(end * step)
        k = end
    return None


def _top_part(parts: ObjectParts, s: np.ndarray) -> None:
    """A narrower layer on top of the body (a lid, a knob, a cap): where the footprint steps in."""
    z = s[:, 2]
    height = float(np.ptp(z))
    if height < 0.01:
        return
    zmin = float(z.min())
    levels = np.linspace(zmin + 0.1 * height, zmin + 0.97 * height, 18)
    center = s[:, :2].mean(axis=0)
    radius = []
    for lv in levels:
        sl = s[np.abs(z - lv) < max(0.02 * height, 0.002)]
        radius.append(np.percentile(np.linalg.norm(sl[:, :2] - center, axis=1), 90) if len(sl) >= 8 else np.nan)
    radius = np.asarray(radius)
    if np.all(np.isnan(radius)):
        return
    body_r = float(np.nanmax(radius[: len(radius) // 2 + 1]))
    top_r = radius[-1]
    if not np.isfinite(top_r) or top_r > 0.8 * body_r:
        return
    # the step: the highest level still as wide as most of the body
    wide = np.flatnonzero(radius >= 0.85 * body_r)
    if len(wide) == 0:
        return
    step_z = float(levels[wide[-1]])
    top = s[z > step_z + 0.002]
    if len(top) < 10:
        return
    c = top.mean(axis=0)
    mid = np.array([c[0], c[1], 0.5 * (step_z + float(z.max()))])
    why = (f"the top {100 * (z.max() - step_z):.1f} cm are narrower ({100 * top_r:.1f} cm against "
           f"{100 * body_r:.1f} cm across the body): a lid, knob or cap")
    parts.candidates.append(PointCandidate("part", "top_part", mid, why, frozenset({"lid", "knob", "cap", "top"})))


def _panel(parts: ObjectParts, s: np.ndarray) -> None:
    """A tall thin plate above a low base (a laptop's lid): its plane, its hinge line and its free edge."""
    z = s[:, 2]
    height = float(np.ptp(z))
    px = max(0.004, float(max(parts.extents[:2])) / 100.0)
    occ, lo = _grid(s[:, :2], px)
    rows, cols = _pixels_of(s[:, :2], lo, px, occ.shape)
    top = np.zeros(occ.shape)
    np.maximum.at(top, (rows, cols), z - z.min())
    seen = top[occ > 0]
    base_h = float(np.percentile(seen, 40))
    if base_h <= 0 or height < 3.0 * base_h or height < 0.06:
        return
    upper = s[z > z.min() + base_h + 0.3 * (height - base_h)]
    if len(upper) < 50:
        return
    centroid = upper.mean(axis=0)
    _, sv, vt = np.linalg.svd(upper - centroid, full_matrices=False)
    normal = vt[2]
    thickness = float(np.ptp((upper - centroid) @ normal))
    if thickness > 0.25 * height or abs(normal[2]) > 0.75:
        return  # not a plate, or a plate lying flat (part of the base)
    hinge_axis = np.cross(normal, [0.0, 0.0, 1.0])
    hinge_axis /= np.linalg.norm(hinge_axis)
    base_top = float(z.min()) + base_h
    # the plate's line on the base: its lowest points
    plate = s[np.abs((s - centroid) @ normal) < max(thickness, 0.01)]
    low = plate[plate[:, 2] < base_top + 0.02]
    if len(low) < 5:
        low = plate[plate[:, 2] <= np.percentile(plate[:, 2], 5)]
    origin = low.mean(axis=0)
    origin[2] = base_top
    # along the plate, up from the hinge, and the opening angle from the base (0 = lying on the base)
    up_dir = np.cross(hinge_axis, normal)
    if up_dir[2] < 0:
        up_dir = -up_dir
    base_pts = s[z < base_top + 0.005]
    to_base = base_pts[:, :2].mean(axis=0) - origin[:2]
    to_base = np.append(to_base / max(np.linalg.norm(to_base), 1e-9), 0.0)
    opening = float(np.degrees(np.arccos(np.clip(up_dir @ to_base, -1.0, 1.0))))
    # the rotation about +hinge_axis that turns up_dir towards the base closes the part
    closing = float(np.sign(np.cross(up_dir, to_base) @ hinge_axis)) or 1.0
    parts.hinge = Hinge(origin, hinge_axis, opening, closing,
                        f"a plate {100 * (height - base_h):.1f} cm tall, {100 * thickness:.1f} cm thick, above a "
                        f"{100 * base_h:.1f} cm base, at {opening:.0f} deg from it; the hinge where it meets the base")
    free = plate[plate[:, 2] >= plate[:, 2].max() - 0.01].mean(axis=0)
    # outer face: the side facing away from the base
    outward = -to_base - (-to_base @ up_dir) * up_dir
    outward /= max(np.linalg.norm(outward), 1e-9)
    push = origin + 0.85 * (free - origin)
    parts.candidates.append(PointCandidate("part", "panel_edge", free, f"{parts.hinge.why}: its free edge",
                                           frozenset({"lid", "panel", "edge", "door"}), outward))
    parts.candidates.append(PointCandidate("part", "panel_push", push, f"{parts.hinge.why}: on its outer face "
                                           "near the free edge", frozenset({"lid", "panel", "door", "push"}),
                                           outward))


SKIRT_HEIGHT = 0.012  # m: a reconstruction may grow a thin skirt of table points round an object's foot
SKIRT_MARGIN = 0.012  # m beyond the footprint of what stands above it
# a low piece of at least LYING_PART_MIN_CELLS grid cells that starts within LYING_PART_MAX_GAP of the footprint and
# reaches farther than LYING_PART_MIN_REACH out is a part lying flat when narrow: at most LYING_PART_MAX_WIDTH wide and
# LYING_PART_ELONGATION times as long as wide (a stem the reconstruction widened, or its end beyond a gap; not a
# base plate the walls stand on, nor a stray patch of noise), and when it leaves the footprint outwards: its reach
# out spans at least LYING_PART_RADIAL of its length (a strip of noise along the foot runs round it instead: under a
# teapot's handle, pour_tea 10083, the strip pulled the handle down to the table)
LYING_PART_MIN_REACH = 0.035  # m: a handle's smear reached 2.6 cm (pour_tea 10083), a stem's end 3.9 cm or more
LYING_PART_MAX_GAP = 0.04  # m
LYING_PART_MAX_WIDTH = 0.07  # m
LYING_PART_ELONGATION = 1.5
LYING_PART_MIN_CELLS = 20  # of 3 mm: 1.8 cm^2
LYING_PART_RADIAL = 0.6


HANDLE_GRIP_MAX_SHARE = 0.45  # of the vessel's height: a handle is held below halfway up (dev pots: 0.37-0.53)


def _handle_grip_height(part: np.ndarray, outward: np.ndarray, floor: float = 0.0,
                        top: float | None = None) -> float:
    """Where to grasp a vessel's handle: a little above halfway up its outer bar (the outer 12 mm of ``part``
    along ``outward``, the samples' distances out), and no higher than the middle of the part's height: where the
    reconstruction kept only the top of the outer bar, the bar alone put the grasp on the upper spoke (pour_tea
    10088: 2.9 cm high; the pot turned in the hand). A handle stands clear of the table: the part's samples within
    SKIRT_HEIGHT of the object's bottom (``floor``) are noise on the table and do not count (pour_tea 10115: such a
    strip below a handle whose lower half was not reconstructed put the grasp 4 mm high; every grasp hit the
    table). Nor higher than HANDLE_GRIP_MAX_SHARE of the vessel's height (``top`` over ``floor``): where only the
    upper spoke was reconstructed the grasp sat on it and the pot swung 45 degrees in the hand (pour_tea 10125:
    9.7 cm against the true 7.0)."""
    above = part[:, 2] > floor + SKIRT_HEIGHT
    if above.sum() >= 10:
        part, outward = part[above], outward[above]
    bar = part[outward >= outward.max() - 0.012]
    lo_z, hi_z = np.percentile(part[:, 2], [5, 95])
    grip = min(float(bar[:, 2].min() + 0.6 * np.ptp(bar[:, 2])), float(0.5 * (lo_z + hi_z)))
    return grip if top is None else min(grip, floor + HANDLE_GRIP_MAX_SHARE * (top - floor))


def _opposite_pair(found: list[PointCandidate], reach_of: list[float]) -> tuple[int, int] | None:
    """The two parts on opposite sides of the body (outward directions more than 120 degrees apart) that reach
    furthest out together, or None; with a third part only when it reaches less far than either (more parts: a
    cabinet with its drawer out, pour_tea's rule does not apply)."""
    if len(found) > 3:
        return None
    best, pair = -1.0, None
    for i in range(len(found)):
        for j in range(i + 1, len(found)):
            ni, nj = found[i].normal, found[j].normal
            if ni is None or nj is None or float(ni @ nj) >= -0.5:
                continue
            if reach_of[i] + reach_of[j] > best:
                best, pair = reach_of[i] + reach_of[j], (i, j)
    if pair is not None and len(found) == 3:
        third = ({0, 1, 2} - set(pair)).pop()
        if reach_of[third] >= min(reach_of[pair[0]], reach_of[pair[1]]):
            return None
    return pair


def _without_skirt(s: np.ndarray) -> np.ndarray:
    """Drop samples of a thin band at the foot that reach out beyond the footprint of the object above it
    (depth noise at the table joins a rim of table points to the mask); a flat object keeps its samples, and
    so does a narrow low piece near the footprint reaching more than LYING_PART_MIN_REACH out of it, away from
    it: a part lying flat on the table (a flower's stem, whose far end stands lower than the skirt's height), not a
    rim of noise nor a base plate (a cabinet's, round which only the walls stand above the band)."""
    z = s[:, 2] - s[:, 2].min()
    if np.ptp(z) < 3 * SKIRT_HEIGHT:
        return s
    low = z < SKIRT_HEIGHT
    above = s[(z >= SKIRT_HEIGHT) & (z < 0.5 * np.ptp(z))]
    if len(above) < 30 or low.sum() < 10:
        return s
    px = 0.003
    occ, lo = _grid(np.concatenate([above[:, :2], s[low, :2]]), px)
    occ[:] = 0
    rows, cols = _pixels_of(above[:, :2], lo, px, occ.shape)
    occ[rows, cols] = 1
    footprint = cv2.dilate(_fill(occ), _disk(int(round(SKIRT_MARGIN / px))))  # filled: a cup's floor stays
    rows, cols = _pixels_of(s[low, :2], lo, px, occ.shape)
    outside = np.zeros_like(occ)
    outside[rows, cols] = 1
    outside &= 1 - footprint
    # pieces of the band outside the footprint (joined across gaps of up to 1.2 cm: a stem seen in stretches), and
    # how far each reaches
    count, pieces = cv2.connectedComponents(cv2.dilate(outside, _disk(2)), connectivity=8)
    reach = cv2.distanceTransform((1 - footprint).astype(np.uint8), cv2.DIST_L2, 5) * px
    lying = np.zeros(count, bool)
    for k in range(1, count):
        rows_k, cols_k = np.nonzero((pieces == k) & (outside > 0))
        out_k = reach[rows_k, cols_k]
        if len(rows_k) < LYING_PART_MIN_CELLS or out_k.max() <= LYING_PART_MIN_REACH \
                or out_k.min() > LYING_PART_MAX_GAP:
            continue
        (_, _), (w, h), _ = cv2.minAreaRect(np.column_stack([cols_k, rows_k]).astype(np.float32))
        short, long = (min(w, h) + 1) * px, (max(w, h) + 1) * px
        radial = float(out_k.max() - out_k.min()) >= LYING_PART_RADIAL * long
        lying[k] = short <= min(LYING_PART_MAX_WIDTH, long / LYING_PART_ELONGATION) and radial
        if DEBUG:
            print(f"  low piece: {len(rows_k)} cells, {out_k.min():.3f} to {out_k.max():.3f} out, "
                  f"{short:.3f} x {long:.3f}: {'lying' if lying[k] else 'skirt'}")
    keep = np.ones(len(s), bool)
    drop = (footprint[rows, cols] == 0) & ~lying[pieces[rows, cols]]
    keep[np.flatnonzero(low)[drop]] = False
    return s[keep] if keep.sum() >= 0.5 * len(s) else s


PART_SECTOR_DEG = 35.0  # the body's top is sought away from the sides where its parts leave it


def _away_from_parts(body: np.ndarray, parts: ObjectParts) -> np.ndarray:
    """Body samples outside the azimuth sectors of its handles and spouts: a spout's root rises above the rim
    on the body's wall, so the rim, the top and the opening are read on the other sides."""
    dirs = [c.normal[:2] / np.linalg.norm(c.normal[:2]) for c in parts.candidates
            if c.kind in ("handle", "tip") and c.normal is not None and "stick" not in c.tags
            and np.linalg.norm(c.normal[:2]) > 1e-6]
    if not dirs:
        return body
    centre = 0.5 * (body[:, :2].min(axis=0) + body[:, :2].max(axis=0))
    d = body[:, :2] - centre
    n = np.linalg.norm(d, axis=1)
    keep = np.ones(len(body), bool)
    far = n > 1e-6
    for u in dirs:
        cos = np.where(far, (d @ u) / np.maximum(n, 1e-9), -1.0)
        keep &= cos < np.cos(np.radians(PART_SECTOR_DEG))
    return body[keep] if keep.sum() >= 0.3 * len(body) else body


def _handle_from_observed(parts: ObjectParts, seen: np.ndarray, short: float) -> None:
    """When the mesh shows no handle, look for one in what the cameras saw: a completed mesh may close an
    unseen face right where a handle stands (a cabinet seen from behind shows only its handle's top)."""
    alt = ObjectParts(samples=seen, extents=np.ptp(seen, axis=0))
    _protrusions(alt, seen, short)
    handle = alt.get("handle")
    if handle is None:
        return
    handle.why = f"{handle.why} (found in the observed points only)"
    handle.tags = handle.tags | {"observed"}
    # a mesh part on the handle's side that was read as something else gives way to what the cameras saw
    assert handle.normal is not None
    parts.candidates[:] = [c for c in parts.candidates if not (c.kind == "tip" and "spout" in c.tags and
                                                             c.normal is not None and float(c.normal @ handle.normal)
                                                             > np.cos(np.radians(SIDE_DEG)))]
    parts.candidates.append(handle)
    spout = alt.get("spout_tip")
    if spout is not None and not any(c.name == "spout_tip" for c in parts.candidates):
        spout.why = f"{spout.why} (found in the observed points only)"
        parts.candidates.append(spout)
    face = alt.get("front_face")
    if face is not None:
        parts.candidates.append(face)
        parts.front, parts.front_depth = alt.front, alt.front_depth
        parts.protrusion_depth, parts.handle_reach = alt.protrusion_depth, alt.handle_reach


def object_parts(vertices: np.ndarray, faces: np.ndarray, *, open_top: bool | None, seed: int = 0,
                 observed: np.ndarray | None = None) -> ObjectParts:
    """Candidates of one object from its canonical mesh (vertices in the canonical frame); ``observed`` are
    the points the cameras saw of it (canonical frame), where parts are located when they were seen."""
    if len(vertices) < 4 or len(faces) < 4:
        raise DegenerateGeometryError(f"mesh has {len(vertices)} vertices and {len(faces)} faces: no candidates")
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    count = int(np.clip(mesh.area / MAX_SAMPLE_SPACING**2, SAMPLES, MAX_SAMPLES))
    s, _ = trimesh.sample.sample_surface(mesh, count, seed=seed)
    s = _without_skirt(np.asarray(s, float))
    lo, hi = s.min(axis=0), s.max(axis=0)
    extents = hi - lo
    parts = ObjectParts(samples=s, extents=extents)
    if float(np.max(extents)) < 0.005:
        raise DegenerateGeometryError(f"object is {100 * np.max(extents):.2f} cm across: too small for candidates")
    mid = 0.5 * (lo + hi)
    C = parts.candidates
    C.append(PointCandidate("centroid", "centroid", np.array([mid[0], mid[1], mid[2]]), "the bounding box centre"))
    bottom = s[s[:, 2] <= lo[2] + TOP_BAND]
    bc = bottom.mean(axis=0) if len(bottom) else mid
    C.append(PointCandidate("bottom_center", "bottom_center", np.array([bc[0], bc[1], lo[2]]),
                            "centre of the lowest surface", normal=np.array([0.0, 0.0, -1.0])))
    horizontal = [np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])]
    for axis, name in zip(horizontal, ("x", "y")):
        for sign, sname in ((1.0, "+"), (-1.0, "-")):
            _, tip = _band_centroid(s, axis, max(0.1 * float(np.ptp(s @ axis)), 0.005), sign)
            C.append(PointCandidate("axis_end", f"end_{sname}{name}", tip, f"the extreme along {sname}{name}",
                                    normal=sign * axis))
    long_i = int(np.argmax(extents[:2]))
    short = float(min(extents[0], extents[1]))
    body = s
    ratio = float(extents[long_i]) / max(short, 1e-4)
    flat = float(extents[2]) <= FLAT * short  # a lying stick is flat; a reconstruction may widen it, not raise it
    if ratio >= ELONGATED or (ratio >= ELONGATED_FLAT and flat):
        _stick(parts, s, horizontal[long_i], None if observed is None else _without_skirt(np.asarray(observed)))
    else:
        seen = None if observed is None else _without_skirt(np.asarray(observed, float))
        in_part = _protrusions(parts, s, short, seen)
        if not any("handle" in c.tags for c in parts.candidates) and seen is not None and len(seen) >= 200:
            _handle_from_observed(parts, seen, short)
        face = parts.get("front_face")
        if parts.boxy and face is not None and parts.front is not None and seen is not None and len(seen) >= 100:
            parts.open_depth = _open_depth(seen, parts.front, float(face.p @ parts.front))
        if (~in_part).sum() >= 0.5 * len(s):
            body = s[~in_part]  # a spout rising above the rim must not move the opening or the top
        body = _away_from_parts(body, parts)
        _top_part(parts, body)
        _panel(parts, s)
    body_hi, tc, how = _top_of(body, s, short)
    _lip_opposite_handle(parts, body, body_hi)
    parts.candidates.append(PointCandidate("top_center", "top_center", np.array([tc[0], tc[1], body_hi]),
                            f"centre of the body's highest surface{how}", normal=np.array([0.0, 0.0, 1.0])))
    if open_top or (open_top is None and _looks_open(body)):
        _opening(parts, body, tc if how else None)
    return parts


def _lip_opposite_handle(parts: ObjectParts, body: np.ndarray, top: float) -> None:
    """A vessel with a handle but no spout seen pours over the rim opposite its handle (a jug, a teapot whose
    spout the reconstruction lost): that lip stands in for the spout."""
    handle = parts.get("handle")
    if parts.boxy or handle is None or handle.normal is None or "stick" in handle.tags or parts.get("spout_tip"):
        return
    u = -handle.normal[:2] / max(np.linalg.norm(handle.normal[:2]), 1e-9)
    near_top = body[body[:, 2] >= top - 0.02]
    if len(near_top) < 5:
        return
    t = near_top[:, :2] @ u
    edge = near_top[t >= t.max() - 0.01]
    lip = np.array([*edge[:, :2].mean(axis=0), top])
    parts.candidates.append(PointCandidate(
        "tip", "pour_lip", lip, "no spout was seen: the rim opposite the handle, where a vessel pours over",
        frozenset({"spout", "lip"}), np.array([u[0], u[1], 0.0]), flagged="stands in for a spout not seen"))


def _top_of(body: np.ndarray, s: np.ndarray, short: float) -> tuple[float, np.ndarray, str]:
    """Height and centre of the body's top. A top band far off the body's axis is a part's root that rose
    above the rim (a spout seen only in part): then the axis of the body's footprint gives the centre and the
    band's height comes from the samples around that axis."""
    hi = float(body[:, 2].max())
    band = body[body[:, 2] >= hi - TOP_BAND]
    centre = band[:, :2].mean(axis=0)
    if len(s) < 50 or float(np.ptp(s[:, 2])) < 0.03:
        return hi, centre, ""
    _, axis_xy, _ = _body(s, short, np.ptp(s, axis=0))
    radius = 0.5 * float(short)
    if float(np.linalg.norm(centre - axis_xy)) <= 0.35 * radius:
        return hi, centre, ""
    near = body[np.linalg.norm(body[:, :2] - axis_xy, axis=1) <= 0.9 * radius]
    if len(near) < 20:
        return hi, centre, ""
    top = float(np.percentile(near[:, 2], 98))
    return top, axis_xy, " (on the footprint's axis: the highest band lay off it, on a part's root)"


def _looks_open(s: np.ndarray) -> bool:
    """A cavity open at the top: inside the top rim the surface lies well below it."""
    hi = float(s[:, 2].max())
    height = float(np.ptp(s[:, 2]))
    rim = s[s[:, 2] >= hi - TOP_BAND]
    c = rim[:, :2].mean(axis=0)
    r_rim = float(np.median(np.linalg.norm(rim[:, :2] - c, axis=1)))
    inner = s[np.linalg.norm(s[:, :2] - c, axis=1) < 0.5 * r_rim]
    if len(inner) < 10 or r_rim < 0.01:
        return False
    return float(inner[:, 2].max()) < hi - 0.3 * height


def rim_centre(xy: np.ndarray) -> np.ndarray:
    """Centre of a rim's band of samples: the least-squares circle through them (a rim seen on one side is
    sampled unevenly, and the mean leans to the denser arc: 0.7-1.4 cm on a teapot's rim), else their mean
    where no circle of about their spread fits (too few samples, a straight edge)."""
    mean = xy.mean(axis=0)
    if len(xy) < 8:
        return mean
    A = np.c_[xy, np.ones(len(xy))]
    (d, e, f), _, rank, _ = np.linalg.lstsq(A, -(xy ** 2).sum(axis=1), rcond=None)
    if rank < 3:  # collinear samples: no circle
        return mean
    c = -0.5 * np.array([d, e])
    r2 = float(c @ c - f)
    if r2 <= 0:
        return mean
    r, spread = np.sqrt(r2), float(np.median(np.linalg.norm(xy - mean, axis=1)))
    return c if 0.6 * spread <= r <= 1.6 * spread and np.linalg.norm(c - mean) <= r else mean


def _opening(parts: ObjectParts, s: np.ndarray, centre: np.ndarray | None = None) -> None:
    """The centre of a top opening and four rim points (``centre``: the body's axis, when its top band lay
    off it)."""
    top = parts.get("top_center")
    hi = float(top.p[2]) if top is not None else float(s[:, 2].max())
    rim = s[s[:, 2] >= hi - TOP_BAND]
    if len(rim) < 5:
        rim = s[s[:, 2] >= float(s[:, 2].max()) - TOP_BAND]
    c = rim_centre(rim[:, :2]) if centre is None else np.asarray(centre, float)
    r = float(np.median(np.linalg.norm(rim[:, :2] - c, axis=1)))
    why = f"an opening {100 * 2 * r:.1f} cm across at the top ({100 * hi:.1f} cm high)"
    parts.candidates.append(PointCandidate("opening_center", "opening_center", np.array([c[0], c[1], hi]), why,
                                           frozenset({"opening"}), np.array([0.0, 0.0, 1.0])))
    for i, ang in enumerate((0.0, 0.5 * np.pi, np.pi, 1.5 * np.pi)):
        d = np.array([np.cos(ang), np.sin(ang)])
        parts.candidates.append(PointCandidate("rim", f"rim_{i + 1}", np.array([*(c + r * d), hi]), f"{why}: its rim",
                                               frozenset({"rim"}), np.array([d[0], d[1], 0.0])))
