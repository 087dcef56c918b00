"""Antipodal grasps on a perceived mesh, scored by the interaction-point heatmap, clearance and reach.

A first contact is a point on the object's surface (samples over the whole mesh plus its vertices near the
stage's grasp point: the fused observed cloud the mesh was built from); the closing line runs into the
object along its inward normal, and every place the line leaves the object within the gripper's stroke
whose normal lies in the friction cone is a second contact. The TCP sits midway between the contacts, its
y (closing) axis along the line, its z (approach) axis perpendicular to it: the most downward such axis
and the tilts of ``approach_tilts_deg`` about the closing axis (from above through to the side). A
candidate survives when the open hand clears the table and the other objects, does not cut the object
itself, and the grasp constraint (the TCP at the grasp point, approach within the angle tolerance of the
preferred direction) holds; the survivors are ranked by score and the first one IK reaches (pre-grasp,
grasp, and whatever path the caller adds, e.g. the articulated motion that follows) wins.

A part narrower than the pads and long at the grasp point of a long, thin object (a stem, a pen, a
hammer's handle) turns between closing pads until it lies square across them, so a skewed grasp holds
it in another pose than the plan assumes (a flower grasped 15 degrees off square hangs 15 degrees off
the vase's axis). On such a part (:func:`part_axis`) the grasps within ``max_skew_deg`` of square score
the ``square`` term (weighted to rank them all before any skewed one, which stays a fallback), and the
observed points offer the square closing line itself.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import open3d as o3d
import trimesh

from omnimanip_cli.artifacts.models import Constraint
from omnimanip_cli.geometry.transforms import apply, invert, perpendicular, rotation_angle
from omnimanip_cli.planning.config import GraspParams, OptimizerParams
from omnimanip_cli.planning.gripper import FINGERTIP_REACH, MAX_OPENING, hand_boxes, hand_points
from omnimanip_cli.planning.losses import TorchLoss
from omnimanip_cli.planning.scene import PlanningScene, SceneObject
from omnimanip_cli.planning.sdf import raycasting_scene
from omnimanip_cli.robot import panda

MIN_SIDE_CLEARANCE = 0.003  # the open fingers pass this close to the contacts at the least
LIFT_MARGIN = 1e-4  # m


class NoGraspError(Exception):
    """No antipodal grasp passed; the message says which test removed the last candidates."""


@dataclass
class GraspCandidate:
    T_world_tcp: np.ndarray
    width: float  # distance between the contacts, m
    opening: float  # pad gap while the fingers come in, m
    contacts: np.ndarray  # (2, 3) world
    score: float = 0.0
    terms: dict[str, float] = field(default_factory=dict)

    @property
    def approach(self) -> np.ndarray:
        return self.T_world_tcp[:3, 2]

    def pre_grasp(self, back_off: float) -> np.ndarray:
        T = self.T_world_tcp.copy()
        T[:3, 3] -= back_off * T[:3, 2]
        return T

    def T_tcp_object(self, T_world_object: np.ndarray) -> np.ndarray:
        return invert(self.T_world_tcp) @ np.asarray(T_world_object, float)


@dataclass(frozen=True)
class HeatPoint:
    """An interaction point of the object (world) and its weight in the heatmap."""

    position: np.ndarray
    weight: float


def heat(centres: np.ndarray, points: list[HeatPoint], sigma: float) -> np.ndarray:
    """The interaction-point heatmap at ``centres`` (N, 3): the largest weighted Gaussian, 0..1 (1 without points)."""
    if not points:
        return np.ones(len(centres))
    P = np.stack([p.position for p in points])
    w = np.array([p.weight for p in points])
    d2 = ((centres[:, None, :] - P[None]) ** 2).sum(-1)
    return (w[None] * np.exp(-d2 / (2 * sigma**2))).max(axis=1)


def _outward_mesh(vertices: np.ndarray, faces: np.ndarray) -> trimesh.Trimesh:
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    if mesh.is_volume and mesh.volume < 0:
        mesh.invert()
    return mesh


def first_contacts(mesh: trimesh.Trimesh, count: int, focus: np.ndarray | None, focus_radius: float,
                   rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Surface samples with outward normals: ``count`` over the whole mesh plus the vertices (and more
    samples) within ``focus_radius`` of the focus point."""
    pts, faces = trimesh.sample.sample_surface(mesh, count, seed=int(rng.integers(1 << 31)))
    normals = mesh.face_normals[faces]
    if focus is not None:
        dense, dfaces = trimesh.sample.sample_surface(mesh, count * 4, seed=int(rng.integers(1 << 31)))
        near = np.linalg.norm(dense - focus, axis=1) < focus_radius
        near_v = np.linalg.norm(mesh.vertices - focus, axis=1) < focus_radius
        pts = np.concatenate([pts, dense[near], mesh.vertices[near_v]])
        normals = np.concatenate([normals, mesh.face_normals[dfaces[near]], mesh.vertex_normals[near_v]])
    n = np.linalg.norm(normals, axis=1, keepdims=True)
    keep = n[:, 0] > 0.5
    return pts[keep], normals[keep] / n[keep]


def closing_directions(normals: np.ndarray, preferred: np.ndarray | None, cone_cos: float,
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closing lines into the object from each first contact: straight along the inward normal, and tilted
    within the friction cone to lie perpendicular to the preferred approach (so that the hand can come in
    exactly along it: a lying pen's faceted side still gives a horizontal closing line for a top-down
    grasp). Returns (point index, direction, cosine to the inward normal)."""
    n = len(normals)
    idx, dirs, cos = [np.arange(n)], [-normals], [np.ones(n)]
    if preferred is not None:
        d = -normals - (-normals @ preferred)[:, None] * preferred
        norm = np.linalg.norm(d, axis=1)
        ok = norm > 1e-6
        d[ok] /= norm[ok, None]
        c = np.einsum("ij,ij->i", d, -normals)
        ok &= (c >= cone_cos) & (c < 1.0 - 1e-6)
        idx.append(np.flatnonzero(ok))
        dirs.append(d[ok])
        cos.append(c[ok])
    return np.concatenate(idx), np.concatenate(dirs), np.concatenate(cos)


def antipodal_pairs(mesh: trimesh.Trimesh, points: np.ndarray, normals: np.ndarray, params: GraspParams,
                    preferred: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(contacts 1 (N, 3), contacts 2 (N, 3), cone cosines (N,)) for every exit of a closing line within the
    stroke whose normal lies in the friction cone (both contacts' cosines, the smaller one kept)."""
    cone_cos = float(np.cos(np.arctan(params.friction)))
    max_width = MAX_OPENING - 2 * MIN_SIDE_CLEARANCE
    scene = raycasting_scene(mesh.vertices, mesh.faces)
    which, dirs, cos1 = closing_directions(normals, preferred, cone_cos)
    origins = points[which] - 1e-4 * normals[which]
    rays = np.concatenate([origins, dirs], axis=1).astype(np.float32)
    hits = scene.list_intersections(o3d.core.Tensor(rays))
    splits = hits["ray_splits"].numpy()
    t_hit = hits["t_hit"].numpy().astype(float)
    prim = hits["primitive_ids"].numpy()
    ray = np.repeat(np.arange(len(rays)), np.diff(splits))
    cone = np.einsum("ij,ij->i", mesh.face_normals[prim], dirs[ray]) if len(ray) else np.zeros(0)
    ok = (t_hit >= params.min_width) & (t_hit <= max_width) & (cone >= cone_cos)
    ray, t_hit, cone = ray[ok], t_hit[ok], np.minimum(cone[ok], cos1[ray[ok]])
    p1 = points[which[ray]]
    return p1, p1 + t_hit[:, None] * dirs[ray], cone


def _rodrigues(axes: np.ndarray, angle: float) -> np.ndarray:
    """Rotations (N, 3, 3) by one angle about unit axes (N, 3)."""
    K = np.zeros((len(axes), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -axes[:, 2], axes[:, 1], -axes[:, 0]
    K -= K.transpose(0, 2, 1)
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * K @ K


@dataclass
class GraspSet:
    """Candidate grasps as arrays (one row each)."""

    T: np.ndarray  # (N, 4, 4) TCP poses
    width: np.ndarray  # (N,)
    contacts: np.ndarray  # (N, 2, 3)
    antipodal: np.ndarray  # (N,) cosine of the second contact's normal to the closing line
    observed: np.ndarray | None = None  # (N,) bool: measured on the observed points, not the mesh

    def __post_init__(self) -> None:
        if self.observed is None:
            self.observed = np.zeros(len(self.T), bool)

    def __len__(self) -> int:
        return len(self.T)

    def subset(self, idx: np.ndarray) -> GraspSet:
        assert self.observed is not None
        return GraspSet(self.T[idx], self.width[idx], self.contacts[idx], self.antipodal[idx], self.observed[idx])

    @staticmethod
    def joined(a: GraspSet, b: GraspSet) -> GraspSet:
        assert a.observed is not None and b.observed is not None
        return GraspSet(np.concatenate([a.T, b.T]), np.concatenate([a.width, b.width]),
                        np.concatenate([a.contacts, b.contacts]), np.concatenate([a.antipodal, b.antipodal]),
                        np.concatenate([a.observed, b.observed]))


PART_RADIUS = 0.02  # m: the observed points this close to the grasp point show the part the pads close on
PART_MIN_ELONGATION = 2.0  # ratio of the footprint's spreads along and across for a long part
PART_MIN_POINTS = 12
OBJECT_MIN_ELONGATION = 3.0  # ratio of the object's footprint spreads along and across for a long, thin object
PART_ALONG_COS = float(np.cos(np.radians(30.0)))  # the part runs this close to the object's long axis
TURN_ALONG_APPROACH_COS = float(np.cos(np.radians(30.0)))  # a turn about an axis this close to the approach


def _footprint_axes(points: np.ndarray, approach: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The points seen along ``approach`` (centred, projected) with the eigenvalues and eigenvectors of their
    spread, largest last."""
    flat = points - np.outer(points @ approach, approach)
    flat -= flat.mean(axis=0)
    values, vectors = np.linalg.eigh(flat.T @ flat / len(flat))
    return flat, values, vectors


def part_axis(points: np.ndarray, focus: np.ndarray, approach: np.ndarray) -> np.ndarray | None:
    """The long axis of a thin part at the grasp point of a long, thin object (unit, perpendicular to
    ``approach``), or None. The part: the observed points within PART_RADIUS of ``focus``, seen along the
    approach, narrower than the pads and clearly longer than wide. The object: all its observed points,
    OBJECT_MIN_ELONGATION times longer than wide, the part running along it (a stem, a pen, a hammer's
    handle). A short object's handle (a teapot's) is no such part: the heavy body turns about the pads
    under its weight, and no closing line on the handle alone decides how it hangs.

    The axis returned is the whole object's: the few points on 4 cm of an 8 mm stem sway their own
    principal axis by depth noise (9.5-11.6 degrees off the true stem on the insert_flower runs whose stem
    end then missed the vase: the pads squared the stem on closing and its end swung 2-3 cm), while the
    object's points along its whole length put it within 2 degrees."""
    local = points[np.linalg.norm(points - focus, axis=1) < PART_RADIUS]
    if len(local) < PART_MIN_POINTS:
        return None
    flat, values, vectors = _footprint_axes(local, approach)
    along, across = vectors[:, 2], vectors[:, 1]
    if values[2] < PART_MIN_ELONGATION**2 * max(values[1], 1e-12):
        return None
    lo, hi = np.percentile(flat @ across, [2, 98])  # a stray depth sample does not widen the part
    if hi - lo > 2 * panda.PAD_HALF_SIZE[0]:
        return None
    _, whole, axes = _footprint_axes(points, approach)
    if whole[2] < OBJECT_MIN_ELONGATION**2 * max(whole[1], 1e-12) or abs(axes[:, 2] @ along) < PART_ALONG_COS:
        return None
    return axes[:, 2] / np.linalg.norm(axes[:, 2])


TURNED_PART_RADIUS = 0.03  # m: the observed points this close to the grasp point (across the approach) show a knob
TURNED_PART_DEPTH = 0.012  # m below the part's top: the upper half of what the pads cover, clear of what it stands on
TURNED_PART_MIN_ELONGATION = 1.2  # a rounder part turns with the hand whatever way the pads close on it
TURNED_PART_STEP_DEG = 2.0


def turned_part_axis(points: np.ndarray, focus: np.ndarray, approach: np.ndarray) -> np.ndarray | None:
    """The long axis across ``approach`` of the part the pads close on (unit), or None when it is round or
    too sparsely seen. The hand turning about its approach axis (a jar's lid by its knob) works the part
    against the pads: a bar held on a skewed closing line turns between them until it lies square, and the
    turn loses that much (a knob held 30 degrees off square turned 117 degrees of 150). The part: the
    observed points within TURNED_PART_RADIUS of ``focus`` across the approach and TURNED_PART_DEPTH of the
    highest of them along it (a knob, not the lid it stands on). Its axis is square to its narrowest
    direction (the 2-98 percentile spread: a stray depth sample does not widen it), which depth noise on a
    short bar's ends sways less than the points' principal axis does."""
    rel = points - focus
    across = rel - np.outer(rel @ approach, approach)
    local = points[np.linalg.norm(across, axis=1) < TURNED_PART_RADIUS]
    if len(local) < PART_MIN_POINTS:
        return None
    height = local @ approach
    local = local[height <= float(np.percentile(height, 5)) + TURNED_PART_DEPTH]
    if len(local) < PART_MIN_POINTS:
        return None
    flat, _, _ = _footprint_axes(local, approach)
    e1 = perpendicular(approach)
    e2 = np.cross(approach, e1)
    angles = np.radians(np.arange(0.0, 180.0, TURNED_PART_STEP_DEG))
    directions = np.outer(np.cos(angles), e1) + np.outer(np.sin(angles), e2)
    lo, hi = np.percentile(flat @ directions.T, [2, 98], axis=0)
    width = hi - lo
    narrow = int(np.argmin(width))
    wide = (narrow + len(angles) // 2) % len(angles)  # square to the narrowest direction
    if width[wide] < TURNED_PART_MIN_ELONGATION * max(float(width[narrow]), 1e-6):
        return None
    return directions[wide]


def observed_candidates(obj: SceneObject, params: GraspParams, focus: np.ndarray | None,
                        preferred: np.ndarray | None, square_to: np.ndarray | None = None) -> GraspSet:
    """Grasps at the grasp point measured on the points the cameras saw: a reconstruction under depth noise
    can smear a thin part as wide as its neighbour (a hammer's handle as wide as its head), leaving no
    antipodal pair on the mesh where the hand should hold. The approach is the preferred direction (else
    from above); per closing direction about it, the observed points between the pads' faces (within the
    pads' width across, and their reach along the approach from the surface) give the width to close on
    and the centre between the outermost ones; the narrowest closing line scores best. ``square_to``: a thin
    part's axis (:func:`part_axis`), whose square closing line is tried too."""
    pts = obj.world_observed
    if focus is None or len(pts) < 10:
        return GraspSet(np.zeros((0, 4, 4)), np.zeros(0), np.zeros((0, 2, 3)), np.zeros(0))
    z = preferred if preferred is not None else np.array([0.0, 0.0, -1.0])
    local = pts[np.linalg.norm(pts - focus, axis=1) < 3 * params.heat_sigma]
    if len(local) < 10:
        return GraspSet(np.zeros((0, 4, 4)), np.zeros(0), np.zeros((0, 2, 3)), np.zeros(0))
    e1 = perpendicular(z)
    e2 = np.cross(z, e1)
    hx, _, hz = panda.PAD_HALF_SIZE
    Ts, widths, contacts = [], [], []
    angles = list(np.radians(np.arange(0.0, 180.0, params.observed_step_deg)))
    if square_to is not None:
        across = np.cross(z, square_to)
        angles.append(float(np.arctan2(across @ e2, across @ e1)))
    for angle in angles:
        y = np.cos(angle) * e1 + np.sin(angle) * e2
        x = np.cross(y, z)
        rel = local - focus
        between = local[np.abs(rel @ x) <= hx]
        if len(between) < 5:
            continue
        top = float(np.percentile(between @ z, 5))  # the surface the pads come down on
        between = between[between @ z <= top + 2 * hz]
        along = (between - focus) @ y
        lo, hi = np.percentile(along, [2, 98])  # a stray depth sample does not widen the grasp
        width = float(hi - lo)
        if not params.min_width <= width <= MAX_OPENING - 2 * MIN_SIDE_CLEARANCE:
            continue
        centre = focus + (lo + hi) / 2.0 * y
        centre = centre + ((top + hz) - centre @ z) * z  # the pads' centre a pad half-length into the part
        for yy in (y, -y):
            T = np.eye(4)
            T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = np.cross(yy, z), yy, z, centre
            Ts.append(T)
            widths.append(width)
            contacts.append([centre - width / 2 * yy, centre + width / 2 * yy])
    if not Ts:
        return GraspSet(np.zeros((0, 4, 4)), np.zeros(0), np.zeros((0, 2, 3)), np.zeros(0))
    w = np.array(widths)
    # across a bar the narrowest closing line is the one both faces meet square: it stands in for the
    # antipodal cosine the points' missing normals cannot give
    return GraspSet(np.stack(Ts), w, np.array(contacts), w.min() / w, np.ones(len(w), bool))


def candidates(obj: SceneObject, params: GraspParams, focus: np.ndarray | None, preferred: np.ndarray | None,
               rng: np.random.Generator) -> GraspSet:
    """Every antipodal grasp pose on ``obj`` (world): per pair, the approach axes perpendicular to the closing
    line (the most downward one tilted by ``approach_tilts_deg``, and the preferred direction's projection),
    each with the closing axis both ways (the hand is symmetric, the wrist is not); never from below."""
    mesh = _outward_mesh(obj.world_vertices, obj.faces)
    pts, normals = first_contacts(mesh, params.samples, focus, 3 * params.heat_sigma, rng)
    p1, p2, cone = antipodal_pairs(mesh, pts, normals, params, preferred)
    if len(p1) == 0:
        return GraspSet(np.zeros((0, 4, 4)), np.zeros(0), np.zeros((0, 2, 3)), np.zeros(0))
    width = np.linalg.norm(p2 - p1, axis=1)
    y = (p2 - p1) / width[:, None]
    centre = (p1 + p2) / 2
    down = np.array([0.0, 0.0, -1.0])
    z0 = down - (y @ down)[:, None] * y
    flat = np.linalg.norm(z0, axis=1) < 1e-3  # vertical closing line: approach horizontally, away from the robot
    out = np.column_stack([centre[:, :2], np.zeros(len(y))])
    z0[flat] = out[flat] - np.einsum("ij,ij->i", out[flat], y[flat])[:, None] * y[flat]
    z0 /= np.linalg.norm(z0, axis=1, keepdims=True)
    axes = [np.einsum("nij,nj->ni", _rodrigues(y, np.radians(a)), z0) for a in params.approach_tilts_deg]
    if preferred is not None:
        zp = preferred - (y @ preferred)[:, None] * y
        ok = np.linalg.norm(zp, axis=1) > 1e-3
        zp[~ok] = z0[~ok]
        axes.append(zp / np.linalg.norm(zp, axis=1, keepdims=True))
    Ts, idx = [], []
    for z in axes:
        for yy in (y, -y):
            T = np.tile(np.eye(4), (len(y), 1, 1))
            T[:, :3, 0], T[:, :3, 1], T[:, :3, 2], T[:, :3, 3] = np.cross(yy, z), yy, z, centre
            Ts.append(T)
            idx.append(np.arange(len(y)))
    T_all, i_all = np.concatenate(Ts), np.concatenate(idx)
    keep = T_all[:, 2, 2] < 0.3
    T_all, i_all = T_all[keep], i_all[keep]
    return GraspSet(T_all, width[i_all], np.stack([p1, p2], axis=1)[i_all], cone[i_all])


def _hand_clearance(scene: PlanningScene, obj: SceneObject, T: np.ndarray, opening: float, n_points: int,
                    observed: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per pose of ``T`` (N, 4, 4): the hand's clearance from the table and from the other objects, and the
    deepest cut into the object itself (m): its mesh, or where ``observed`` is set its observed points
    (how deep the deepest of them lies inside the hand's boxes)."""
    local_pts = hand_points(opening, n_points)
    pts = (np.einsum("nij,kj->nki", T[:, :3, :3], local_pts) + T[:, None, :3, 3]).reshape(-1, 3)
    n = len(T)
    table = scene.table.height_of(pts).reshape(n, -1).min(axis=1)
    others = scene.distance(pts, obj.name).reshape(n, -1).min(axis=1)
    local = (pts - obj.T_world_canon[:3, 3]) @ obj.T_world_canon[:3, :3]
    cut = -obj.sdf.query(local).reshape(n, -1).min(axis=1)
    if observed is not None and observed.any():
        cut[observed] = _points_in_hand(obj.world_observed, T[observed], opening)
    return table, others, cut


def _points_in_hand(points: np.ndarray, T: np.ndarray, opening: float) -> np.ndarray:
    """Per pose (N, 4, 4): how deep ``points`` (world) lie inside the open hand's boxes, the third deepest
    (a stray depth sample or two does not block a grasp)."""
    out = np.zeros(len(T))
    boxes = hand_boxes(opening)
    for k, Tk in enumerate(T):
        local = (points - Tk[:3, 3]) @ Tk[:3, :3]
        depth = np.max([np.min(b.half - np.abs(local - b.centre), axis=1) for b in boxes], axis=0)
        out[k] = max(0.0, float(np.sort(depth)[-3])) if len(depth) >= 3 else 0.0
    return out


def rank_grasps(scene: PlanningScene, obj: SceneObject, constraint: Constraint | None, heat_points: list[HeatPoint],
                params: GraspParams, optimizer: OptimizerParams, rng: np.random.Generator,
                keep: int | None = None, turn_axis: np.ndarray | None = None) -> list[GraspCandidate]:
    """The grasps on ``obj`` that meet the grasp constraint and keep the open hand clear, best first (at most
    ``keep``, collision-tested in score order); NoGraspError says which test removed the last ones.
    ``turn_axis``: the axis (world) the next stage turns the hand about; where it runs along the approach, a
    bar-shaped part at the grasp point is held square across (:func:`turned_part_axis`)."""
    T_obj = obj.T_world_canon
    focus = preferred = None
    if constraint is not None:
        focus = apply(T_obj, np.asarray(constraint.passive.p, float))
        v = T_obj[:3, :3] @ np.asarray(constraint.passive.v, float)
        preferred = v / np.linalg.norm(v)
    approach = preferred if preferred is not None else np.array([0.0, 0.0, -1.0])
    axis = None if focus is None else part_axis(obj.world_observed, focus, approach)
    if axis is None and focus is not None and turn_axis is not None and \
            abs(float(np.dot(turn_axis, approach))) >= TURN_ALONG_APPROACH_COS * np.linalg.norm(turn_axis):
        axis = turned_part_axis(obj.world_observed, focus, approach)
    cands = GraspSet.joined(candidates(obj, params, focus, preferred, rng),
                            observed_candidates(obj, params, focus, preferred, axis))
    if not len(cands):
        raise NoGraspError(f"no antipodal pair on {obj.name}'s mesh within the gripper's {MAX_OPENING * 100:.0f} cm "
                           f"stroke and a friction cone of mu={params.friction}")
    if constraint is not None:
        d, a, met = TorchLoss.of_constraint(constraint, np.eye(4), T_obj, optimizer).errors(cands.T)
        if not met.any():
            i = int(np.argmin(_gap(constraint, d, a)))
            raise NoGraspError(f"none of the {len(cands)} antipodal grasps on {obj.name} meets the grasp constraint: "
                               f"the closest misses {_miss(constraint, float(d[i]), float(a[i]))}")
        cands = cands.subset(np.flatnonzero(met))
    ref = preferred if preferred is not None else np.array([0.0, 0.0, -1.0])
    w = params.weights
    terms = {"heat": heat(cands.T[:, :3, 3], heat_points, params.heat_sigma),
             "approach": (1.0 + cands.T[:, :3, 2] @ ref) / 2.0, "antipodal": cands.antipodal,
             "square": np.ones(len(cands)) if axis is None else
             (np.abs(cands.T[:, :3, 1] @ axis) <= np.sin(np.radians(params.max_skew_deg))).astype(float)}
    score = sum(w.get(k, 0.0) * v for k, v in terms.items())
    kept: list[GraspCandidate] = []
    order = np.argsort(-score, kind="stable")
    assert cands.observed is not None
    for chunk in np.array_split(order, max(1, int(np.ceil(len(order) / 64)))):
        T, clear, openings = _clear_opened(scene, obj, cands.T[chunk], cands.width[chunk], params,
                                           cands.observed[chunk])
        for j, i in enumerate(chunk):
            if np.isfinite(clear[j]):
                terms_i = {k: float(v[i]) for k, v in terms.items()}
                terms_i["clearance"] = float(min(clear[j], 0.03) / 0.03)
                kept.append(GraspCandidate(T[j], float(cands.width[i]), float(openings[j]), cands.contacts[i],
                                           float(score[i] + w.get("clearance", 0.0) * terms_i["clearance"]),
                                           terms_i))
        if keep is not None and len(kept) >= keep:
            break
    if not kept:
        raise NoGraspError(f"all {len(cands)} antipodal grasps on {obj.name} that meet the grasp constraint make the "
                           "open hand hit the table, another object or the object itself")
    return sorted(kept, key=lambda c: -c.score)[:keep]


def _clear_opened(scene: PlanningScene, obj: SceneObject, T: np.ndarray, width: np.ndarray, params: GraspParams,
                  observed: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_clear` at the opening each grasp comes in with (width plus the finger clearance each side), and
    for a grasp measured on the observed points ``observed_extra_opening`` more where the hand still clears: a
    bar seen from one side measures narrower than it is, its centre off towards the camera, and a pad opened
    only by the clearance would come down on its unseen side. Returns the poses, clearances and openings."""
    plain = np.minimum(MAX_OPENING, width + 2 * params.finger_clearance)
    wide = observed & (params.observed_extra_opening > 0)
    openings = np.where(wide, np.minimum(MAX_OPENING, plain + 2 * params.observed_extra_opening), plain)
    T_out, clear = _clear(scene, obj, T, openings, params, observed)
    retry = np.flatnonzero(wide & ~np.isfinite(clear))
    if len(retry):
        T_out[retry], clear[retry] = _clear(scene, obj, T[retry], plain[retry], params, observed[retry])
        openings[retry] = plain[retry]
    return T_out, clear, openings


def _clear(scene: PlanningScene, obj: SceneObject, T: np.ndarray, openings: np.ndarray, params: GraspParams,
           observed: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The grasp poses (raised along the approach, by up to 3/4 of the pads' reach past the TCP, to keep the
    fingertips off the table: the pads still cover a thin lying object, as the simulator's oracles hold a
    pen) and their clearance (inf where the open hand hits the table, another object or the object itself
    at the grasp or the pre-grasp; for a grasp measured on the observed points, ``observed``, the object
    itself is those points, since its mesh is what they contradict)."""
    T = T.copy()
    out = np.full(len(T), np.nan)
    for opening in np.unique(openings):
        sel = np.flatnonzero(openings == opening)
        Ts = T[sel]
        table, others, cut = _hand_clearance(scene, obj, Ts, float(opening), 60, observed[sel])
        rise = -(Ts[:, :3, 2] @ scene.table.normal)
        # lifted to a hair above the clearance: lifted exactly onto it, rounding fails the test below
        target = params.min_clearance + LIFT_MARGIN
        shift = np.where(rise > 0.2, (target - table) / np.maximum(rise, 0.2), np.inf)
        lift = (table < params.min_clearance) & (shift <= 0.75 * FINGERTIP_REACH)
        Ts[lift, :3, 3] -= shift[lift, None] * Ts[lift, :3, 2]
        if lift.any():
            table[lift], others[lift], cut[lift] = (a[lift] for a in _hand_clearance(scene, obj, Ts, float(opening),
                                                                                        60, observed[sel]))
        pre = Ts.copy()
        pre[:, :3, 3] -= params.pre_grasp * Ts[:, :3, 2]
        table_pre, others_pre, cut_pre = _hand_clearance(scene, obj, pre, float(opening), 60, observed[sel])
        ok = (np.minimum.reduce([table, table_pre, others, others_pre]) >= params.min_clearance) & \
            (np.maximum(cut, cut_pre) <= params.max_self_penetration)
        T[sel] = Ts
        out[sel] = np.where(ok, np.minimum(table, others), np.nan)
    return T, out


def _gap(c: Constraint, d: np.ndarray, a: np.ndarray) -> np.ndarray:
    """How far grasps miss the constraint, in units of its tolerances (the larger term)."""
    out = np.zeros(len(d))
    if c.distance is not None:
        out = np.maximum(out, d / c.distance.tolerance)
    if c.angle is not None:
        out = np.maximum(out, a / c.angle.tolerance_deg)
    return out


def _miss(c: Constraint, d: float, a: float) -> str:
    parts = []
    if c.distance is not None and d > c.distance.tolerance:
        parts.append(f"the grasp point by {d * 100:.1f} cm (L_C distance, tolerance "
                     f"{c.distance.tolerance * 100:.1f} cm)")
    if c.angle is not None and a > c.angle.tolerance_deg:
        parts.append(f"the approach direction by {a:.0f} deg (L_C angle, tolerance {c.angle.tolerance_deg:.0f} deg)")
    return " and ".join(parts) or "nothing"


def choose_grasp(ranked: list[GraspCandidate], reachable: Callable[[GraspCandidate], bool],
                 max_checks: int, exclude: Sequence[np.ndarray] = ()) -> GraspCandidate:
    """The best-ranked grasp that ``reachable`` accepts (IK along the pre-grasp, grasp and what follows),
    passing over those at the poses of ``exclude`` (within 1 mm and 1 degree: grasps a later stage could
    not be planned with)."""
    for cand in ranked[:max_checks]:
        if any(_same_pose(cand.T_world_tcp, T) for T in exclude):
            continue
        if reachable(cand):
            return cand
    raise NoGraspError(f"none of the {min(len(ranked), max_checks)} best antipodal grasps is reachable "
                       "(IK fails on the pre-grasp, the grasp or the motion after it)"
                       + (f", other than the {len(exclude)} already tried" if exclude else ""))


def _same_pose(a: np.ndarray, b: np.ndarray) -> bool:
    return bool(np.linalg.norm(a[:3, 3] - b[:3, 3]) < 1e-3 and rotation_angle(a[:3, :3], b[:3, :3]) < np.radians(1.0))
