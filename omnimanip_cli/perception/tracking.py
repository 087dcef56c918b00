"""6D pose tracking of known objects from depth: point-to-plane ICP against each object's mesh.

Each update takes one observation (every camera, the wrist camera included), back-projects the
depth subsampled to about ``max_width`` pixels across (sparser in a camera where even the smallest
tracked object's box spans more than ``object_pixels``: a cabinet filling the view), drops the support
plane and regions the caller excludes (the robot's own hand), and for each object:

1. crops the cloud to the object's predicted box (plus a margin), keeps the points that lie closer
   to this object's surface than to any other tracked object's, voxel-downsamples them;
2. runs point-to-plane ICP (open3d, Tukey loss) from the predicted pose through passes of shrinking
   correspondence distance, and crops again around the new estimate while it keeps moving;
3. when too few cropped points fit the mesh (the object jumped, or was pushed), searches around the
   last pose, in the support plane: the model shifted over a grid of rings out to ``recover_radius``
   is scored by the observed points near its surface (all shifts at once, by lookups in a voxel grid of
   the space near the model's surface), the best few distinct places seed an ICP, the fit with the most
   inliers wins (not for a held object: it is where the hand is).

An object resting on the support plane (every object not in ``held``) is tracked in the plane: its
height and tilt stay as predicted, only its position along the plane and its turn about the plane's
normal follow the data. That removes what a partial view leaves unconstrained (a cup's vertical
walls say nothing of its height once the hand hides its rim). A held object is tracked in 6D.
A resting object whose fit has fewer than ``min_visible`` times the inliers of its first fit is mostly
hidden (by the arm reaching over it): it is reported unseen rather than slid along what is left of it.
Both counts are taken per point its mesh could give in the views of the time (:func:`expected_samples`):
the wrist camera moves and the strides change with what else is tracked, and a pen holder seen from the
hand carrying the pen over it gave half the points of its first fit, unhidden (insert_pen 10341 under a
5 cm push: tracked to its new place, never re-targeted).
A body of revolution (symmetry ``rotational``) keeps its predicted rotation about its own axis: ICP
cannot observe it, and a drifting yaw would turn every target defined relative to the object. Asked for
(``score_prediction``), a held object's result also carries the prediction's fitness on the points
cropped around it, so the caller can tell a slip (the prediction no longer fits) from ICP sliding along
a thin or round part (both fit alike).

Poses map canonical coordinates to the world (``T_world_object``), as poses.json does. A reconstructed
mesh does not fit the data it came from exactly (its completed back, its smoothing): the first fit of
each object anchors an offset, and the tracker reports the initial pose moved by the tracked motion,
so an object that has not moved reads exactly where perception put it.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import open3d as o3d
import trimesh
from scipy.ndimage import distance_transform_edt
from scipy.spatial import cKDTree

from omnimanip_cli.environment.config import TrackingConfig
from omnimanip_cli.environment.protocol import CameraFrame, Observation
from omnimanip_cli.geometry.camera import backproject_pixels, project
from omnimanip_cli.geometry.transforms import axis_angle, invert, perpendicular, rotation_between
from omnimanip_cli.perception.pointcloud import voxel_downsample

_REG = o3d.pipelines.registration
NEAR_SLACK = 0.05  # m: how far a fit may move beyond its crop within one update, recrops included


@dataclass
class ObjectModel:
    """An object's surface samples and normals in its canonical frame."""

    name: str
    points: np.ndarray  # (N, 3)
    normals: np.ndarray  # (N, 3)
    symmetry: str = "none"
    tree: cKDTree = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self.tree = cKDTree(self.points)
        self.lo = self.points.min(axis=0)
        self.hi = self.points.max(axis=0)
        self._grids: dict[tuple[float, float], SurfaceGrid] = {}

    def surface_grid(self, cell: float, radius: float) -> SurfaceGrid:
        """The cells (of side ``cell``) whose centres lie within ``radius`` of the surface samples, built once."""
        key = (float(cell), float(radius))
        if key not in self._grids:
            self._grids[key] = SurfaceGrid.around(self.points, cell, radius)
        return self._grids[key]


@dataclass
class SurfaceGrid:
    """A boolean voxel grid, in the canonical frame, of the space near an object's surface: counting the points
    near a shifted model costs one lookup per point instead of a tree search."""

    origin: np.ndarray  # canonical coordinates of cell (0, 0, 0)'s corner
    cell: float
    occupied: np.ndarray  # (X, Y, Z) bool

    @classmethod
    def around(cls, points: np.ndarray, cell: float, radius: float) -> SurfaceGrid:
        """Cells whose centres lie within ``radius`` of a cell holding a sample (so within about ``radius`` of the
        sample itself, give or take half a cell's diagonal)."""
        pad = int(np.ceil(radius / cell)) + 1
        origin = points.min(axis=0) - pad * cell
        shape = np.floor((points.max(axis=0) - origin) / cell).astype(int) + pad + 1
        holds = np.zeros(shape, bool)
        holds[tuple(np.floor((points - origin) / cell).astype(int).T)] = True
        return cls(origin, float(cell), distance_transform_edt(~holds) * cell <= radius)

    def contains(self, local: np.ndarray) -> np.ndarray:
        """Which canonical-frame points (any leading shape, last axis 3) fall in a near cell."""
        idx = np.floor((local - self.origin) / self.cell).astype(int)
        ok = np.all((idx >= 0) & (idx < self.occupied.shape), axis=-1)
        out = np.zeros(ok.shape, bool)
        out[ok] = self.occupied[tuple(idx[ok].T)]
        return out


def icp_conditioning(model: ObjectModel) -> float:
    """How well point-to-plane ICP pins the object's pose down: the smallest over the largest eigenvalue of its
    surface's 6x6 information matrix (rows [p x n / L, n], L the samples' RMS radius about their centroid). About
    0 for a surface of revolution (its roll about the axis moves no point off the surface: a stem, a pen, a
    cup); a handle and a spout break that (teapots measured 0.21, flowers 0.008-0.016)."""
    centred = model.points - model.points.mean(axis=0)
    scale = max(float(np.sqrt((centred ** 2).sum(axis=1).mean())), 1e-9)
    rows = np.hstack([np.cross(centred, model.normals) / scale, model.normals])
    eig = np.linalg.eigvalsh(rows.T @ rows / len(rows))
    return float(eig[0] / max(eig[-1], 1e-12))


def object_model(name: str, vertices: np.ndarray, faces: np.ndarray, symmetry: str = "none",
                 samples: int = 1500, seed: int = 0, spacing: float | None = None) -> ObjectModel:
    """Surface samples of a canonical-frame mesh (evenly spread, with the faces' outward normals): ``samples``, or
    more where a large surface needs them to keep neighbouring samples about ``spacing`` apart (a fit's inliers
    are counted by the distance to the nearest sample, so sparse samples count points on the surface as off it)."""
    mesh = trimesh.Trimesh(np.asarray(vertices, float), np.asarray(faces, np.int64), process=False)
    if len(mesh.faces) == 0:
        raise ValueError(f"{name}: the mesh has no faces to track")
    if spacing is not None:
        samples = max(samples, int(np.ceil(float(mesh.area) / spacing ** 2)))
    points, face_index = trimesh.sample.sample_surface_even(mesh, samples, seed=seed)
    if len(points) < samples // 2:  # even sampling may return fewer; top up with plain sampling
        more, more_index = trimesh.sample.sample_surface(mesh, samples - len(points), seed=seed)
        points, face_index = np.vstack([points, more]), np.concatenate([face_index, more_index])
    return ObjectModel(name, np.asarray(points, float), np.asarray(mesh.face_normals[face_index], float), symmetry)


@dataclass
class ExclusionBox:
    """Observed points inside this box (pose of its centre, half extents) are ignored (e.g. the hand)."""

    T_world_box: np.ndarray
    half_extents: np.ndarray


@dataclass
class TrackResult:
    name: str
    pose: np.ndarray  # T_world_object after the update (the prediction when not seen)
    seen: bool
    points: int  # observed points used
    fitness: float  # share of them within the finest correspondence distance
    rmse: float
    recovered: bool = False
    visible: float | None = None  # inliers against the first fit's (1: as well seen as then); resting, anchored
    prior_fitness: float | None = None  # a held object's prediction's fitness, when asked for
    # the fitness, on the points the fit took, of the pose it was asked to be scored at (``score_at``), when
    # the fit lies a centimetre or more from that pose: whether the points say it moved from there
    reference_fitness: float | None = None


SCORE_AT_MIN_MOVE = 0.01  # m: a fit this far from the pose it is to be scored at as well is scored there
EXPECTED_SAMPLES = 1000  # model samples enough to count what an object could give (a ratio to the first count)


def cloud_stride(frame: CameraFrame, k: int, max_width: int, strides: list[int] | None) -> int:
    """The pixel stride :func:`observed_cloud` reads camera ``k``'s depth at."""
    return max(1, int(np.ceil(frame.width / max_width)), strides[k] if strides is not None else 1)


def expected_samples(frames: list[CameraFrame], model: ObjectModel, T_world_model: np.ndarray, max_width: int,
                     strides: list[int] | None, voxel: float) -> float:
    """How many of the cloud's points the object could give, unhidden, at this pose, before the fit's cap: its
    surface samples that face a camera and lie in its view, counted once per pixel at the cloud's stride
    (summed over the cameras) and at most once per ``voxel`` (the cloud is thinned to one point per voxel).
    It follows the object's size in each view and the strides, as the points on an unhidden object do, and
    not what hides it."""
    step = max(1, len(model.points) // EXPECTED_SAMPLES)  # all of a cabinet's 8,500 cost 9 ms an update
    world = _rotate(model.points[::step], T_world_model[:3, :3]) + T_world_model[:3, 3]
    normals = _rotate(model.normals[::step], T_world_model[:3, :3])
    pixels = 0
    seen = np.zeros(len(world), bool)
    for k, f in enumerate(frames):
        T = np.asarray(f.T_world_cam, float)
        facing = np.flatnonzero(np.einsum("ij,ij->i", normals, T[:3, 3] - world) > 0)
        uv, depth = project(world[facing], f.K, T)
        ok = (depth > 0.01) & np.all(np.isfinite(uv), axis=1) & (uv[:, 0] >= 0) & (uv[:, 0] < f.width) \
            & (uv[:, 1] >= 0) & (uv[:, 1] < f.height)
        seen[facing[ok]] = True
        s = cloud_stride(f, k, max_width, strides)
        cells = (uv[ok] / s).astype(np.int64)
        hit = np.zeros((f.height // s + 1, f.width // s + 1), bool)
        hit[cells[:, 1], cells[:, 0]] = True
        pixels += int(hit.sum())
    if not seen.any():
        return 0.0
    idx = np.floor(world[seen] / voxel).astype(np.int64)
    idx -= idx.min(axis=0)
    span = idx.max(axis=0) + 1
    voxels = len(np.unique((idx[:, 0] * span[1] + idx[:, 1]) * span[2] + idx[:, 2]))
    return float(min(pixels, voxels))


def observed_cloud(frames: list[CameraFrame], max_width: int, strides: list[int] | None = None) -> np.ndarray:
    """World points of every camera's depth, each image subsampled to at most ``max_width`` across, and at least
    by its entry of ``strides``."""
    clouds = []
    for k, f in enumerate(frames):
        s = cloud_stride(f, k, max_width, strides)
        K = np.asarray(f.K, float)
        K_sub = np.array([[K[0, 0] / s, 0, K[0, 2] / s], [0, K[1, 1] / s, K[1, 2] / s], [0, 0, 1]])
        cam, _ = backproject_pixels(np.asarray(f.depth)[::s, ::s], K_sub)
        T = np.asarray(f.T_world_cam, float)
        clouds.append(_rotate(cam, T[:3, :3]) + T[:3, 3])
    return np.concatenate(clouds) if clouds else np.zeros((0, 3))


def box_pixels(frame: CameraFrame, T_world_box: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
    """Pixels of ``frame``'s image inside the rectangle bounding the box's projected corners (clipped to the
    image): an upper bound on what the object covers there; 0 when the box is out of view, the whole image when
    a corner lies behind the camera."""
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    uv, depth = project(_rotate(corners, T_world_box[:3, :3]) + T_world_box[:3, 3], frame.K, frame.T_world_cam)
    if np.any(depth <= 0):
        return float(frame.width * frame.height)
    u0, v0 = np.clip(uv.min(axis=0), 0, [frame.width, frame.height])
    u1, v1 = np.clip(uv.max(axis=0), 0, [frame.width, frame.height])
    return float((u1 - u0) * (v1 - v0))


def image_strides(frames: list[CameraFrame], boxes: list[tuple[np.ndarray, np.ndarray, np.ndarray]],
                  object_pixels: int) -> list[int]:
    """Per camera, the largest pixel stride that leaves the smallest tracked object in its view (``boxes``: pose,
    lower and upper corner) at least ``object_pixels`` pixels of its box: a cabinet filling the view gives tens
    of thousands where the fit keeps a few hundred (``max_points``), and reading them all cost most of an update.
    1 where no box is in view or the smallest is small."""
    out = []
    for f in frames:
        areas = [a for a in (box_pixels(f, *b) for b in boxes) if a > 0]
        out.append(max(1, int(np.sqrt(min(areas) / object_pixels))) if areas else 1)
    return out


def _rotate(points: np.ndarray, R: np.ndarray) -> np.ndarray:
    """``points @ R.T`` column by column: a threaded BLAS product of a 3-column array gains nothing and, on
    a loaded machine, stalled for tens of milliseconds (47 ms against 1 ms, measured in the tracker)."""
    return points[:, :1] * R[:, 0] + points[:, 1:2] * R[:, 1] + points[:, 2:3] * R[:, 2]


def _to_local(points: np.ndarray, T_world_frame: np.ndarray) -> np.ndarray:
    """World points in the frame's coordinates."""
    return _rotate(points - T_world_frame[:3, 3], T_world_frame[:3, :3].T)


def _inside(points: np.ndarray, T_world_frame: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    local = _to_local(points, T_world_frame)
    return np.all((local >= lo) & (local <= hi), axis=1)


def _in_plane(T_new: np.ndarray, T_prior: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """``T_prior`` moved by the part of the change to ``T_new`` that keeps it on the plane: the
    translation along the plane and the rotation about its normal."""
    delta = T_new @ invert(T_prior)
    n = normal / np.linalg.norm(normal)
    # the rotation about n closest to delta's: twist of delta's rotation about n
    R = delta[:3, :3]
    u = perpendicular(n)
    v = R @ u
    v -= n * float(n @ v)
    angle = float(np.arctan2(n @ np.cross(u, v), u @ v))
    twist = axis_angle(n, angle)
    out = np.eye(4)
    out[:3, :3] = twist @ T_prior[:3, :3]
    centre = T_prior[:3, 3]
    moved = delta[:3, :3] @ centre + delta[:3, 3]
    step = moved - centre
    out[:3, 3] = centre + step - n * float(n @ step)
    return out


def _keep_axis_rotation(T_new: np.ndarray, T_prior: np.ndarray) -> np.ndarray:
    """``T_new``'s position and axis tilt with ``T_prior``'s rotation about the object's own z axis."""
    out = T_new.copy()
    out[:3, :3] = rotation_between(T_prior[:3, 2], T_new[:3, 2]) @ T_prior[:3, :3]
    return out


class PoseTracker:
    """Tracks the poses of a fixed set of objects over observations."""

    def __init__(self, models: dict[str, ObjectModel], poses: dict[str, np.ndarray], config: TrackingConfig,
                 plane: tuple[np.ndarray, float] | None = None, others: Sequence[ExclusionBox] = ()) -> None:
        """``others``: the boxes of perceived objects that are not tracked (the distractors). A lost object is
        not searched for inside them: a holder hidden by the hand that held a pen over it was found again on a
        can 13 cm away, and the re-target took the pen there (insert_pen, development seed 635)."""
        missing = sorted(set(models) - set(poses))
        if missing:
            raise ValueError(f"no initial pose for tracked objects {missing}")
        self.models = models
        self.others = list(others)
        self.poses = {k: np.asarray(poses[k], float).copy() for k in models}
        self.config = config
        self.plane = (np.asarray(plane[0], float), float(plane[1])) if plane is not None else None
        self.updates = 0
        self.object_updates = 0
        self.seconds = 0.0
        self._offset: dict[str, np.ndarray] = {}  # fitted frame = reported frame @ offset, from the first fit
        # inlier points of the first fit (the object unoccluded) per point its mesh could give then
        self._anchor_points: dict[str, float] = {}
        # ICP aligns to at most model_points samples (open3d builds a search tree of its target at every call;
        # point-to-plane needs no dense target); inliers are counted against all of them (``_scored``)
        self._targets: dict[str, o3d.geometry.PointCloud] = {}
        self._aligners: dict[str, ObjectModel] = {}  # the same samples, for the translation-only alignment
        for name, m in models.items():
            keep = np.arange(len(m.points))
            if len(keep) > config.model_points:
                keep = np.sort(np.random.default_rng(0).choice(len(keep), config.model_points, replace=False))
            pc = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(m.points[keep]))
            pc.normals = o3d.utility.Vector3dVector(m.normals[keep])
            self._targets[name] = pc
            self._aligners[name] = m if len(keep) == len(m.points) else \
                ObjectModel(name, m.points[keep], m.normals[keep], m.symmetry)

    @property
    def hz_per_object(self) -> float | None:
        """Object updates per second of tracker computation (rendering not counted)."""
        return self.object_updates / self.seconds if self.seconds > 0 else None

    def set_pose(self, name: str, pose: np.ndarray) -> None:
        self.poses[name] = np.asarray(pose, float).copy()

    def update(self, obs: Observation, predicted: dict[str, np.ndarray] | None = None,
               exclude: list[ExclusionBox] | None = None, only: list[str] | None = None,
               held: set[str] | frozenset[str] = frozenset(), score_prediction: bool = False,
               score_at: dict[str, np.ndarray] | None = None) -> dict[str, TrackResult]:
        """Track every object (or those in ``only``) from ``obs``. ``predicted`` overrides the last poses as
        ICP starts (a held object moves with the hand); objects in ``held`` are tracked in 6D, the others
        on the support plane (when one is known). ``score_prediction``: held objects' results carry the
        prediction's fitness (``prior_fitness``). ``score_at``: poses (as reported) at which resting objects'
        fits are scored too (``reference_fitness``), where the fit moved from them."""
        names = [n for n in self.models if only is None or n in only]
        if not names:
            return {}
        t0 = time.perf_counter()
        cfg = self.config
        reported = {n: np.asarray((predicted or {}).get(n, self.poses[n]), float) for n in self.models}
        priors = {n: self._to_fit(n, T) for n, T in reported.items()}
        frames = list(obs.cameras.values())
        strides = None if cfg.object_pixels is None else image_strides(
            frames, [(priors[n], self.models[n].lo, self.models[n].hi) for n in names], cfg.object_pixels)
        points = self._near(observed_cloud(frames, cfg.max_width, strides), [priors[n] for n in names], names)
        # visibility is a resting object's measure: a held one's points are the hand's business
        expected = {n: min(expected_samples(frames, self.models[n], priors[n], cfg.max_width, strides, cfg.voxel),
                            cfg.max_points) for n in names if n not in held}
        if self.plane is not None and len(points):
            normal, offset = self.plane
            points = points[points @ normal + offset > cfg.plane_margin]
        for box in exclude or []:
            points = points[~_inside(points, box.T_world_box, -box.half_extents, box.half_extents)]
        results = {}
        for name in names:
            planar = self.plane is not None and name not in held
            at = (score_at or {}).get(name)
            fit = self._track_one(name, points, priors, planar, score_prediction, expected.get(name),
                                  None if at is None else self._to_fit(name, np.asarray(at, float)))
            if fit.seen and name not in self._offset:
                self._offset[name] = invert(reported[name]) @ fit.pose  # anchor: no motion yet
            if fit.seen and name not in self._anchor_points and name in expected:
                self._anchor_points[name] = fit.points * fit.fitness / max(expected[name], 1.0)
            priors[name] = fit.pose
            fit.pose = self._from_fit(name, fit.pose)
            results[name] = fit
            self.poses[name] = fit.pose
        self.updates += 1
        self.object_updates += len(names)
        self.seconds += time.perf_counter() - t0
        return results

    def _near(self, points: np.ndarray, poses: list[np.ndarray], names: list[str]) -> np.ndarray:
        """The points any step of this update may use (the rest of two cameras' views only costs time): per object,
        its box at ``poses`` grown by the crop margin, the recovery search's shifts and a slack for the fits' own
        moves, and the cube around the box's centre holding the recovery search's sphere."""
        cfg = self.config
        keep = np.zeros(len(points), bool)
        for name, T in zip(names, poses):
            m = self.models[name]
            centre, reach = self._recovery_sphere(name, T)
            # the box's world-aligned bounds: its half extents through |R|
            half = np.abs(T[:3, :3]) @ (0.5 * (m.hi - m.lo)) + cfg.crop_margin + cfg.recover_radius + NEAR_SLACK
            if cfg.recover_radius > 0:
                half = np.maximum(half, reach)
            keep |= np.all(np.abs(points - centre) <= half, axis=1)
        return points[keep]

    def _recovery_sphere(self, name: str, T: np.ndarray) -> tuple[np.ndarray, float]:
        """Centre (world) and radius of the ball ``_recover`` searches in for the object at fit pose ``T``."""
        m = self.models[name]
        centre = T[:3, :3] @ (0.5 * (m.lo + m.hi)) + T[:3, 3]
        return centre, self.config.recover_radius + 0.5 * float(np.linalg.norm(m.hi - m.lo))

    def _to_fit(self, name: str, T: np.ndarray) -> np.ndarray:
        return T @ self._offset[name] if name in self._offset else T

    def _from_fit(self, name: str, T: np.ndarray) -> np.ndarray:
        return T @ invert(self._offset[name]) if name in self._offset else T

    # -- one object -----------------------------------------------------------------------------
    def _own_points(self, name: str, points: np.ndarray, T: np.ndarray, priors: dict[str, np.ndarray],
                    margin: float) -> np.ndarray:
        m = self.models[name]
        sel = points[_inside(points, T, m.lo - margin, m.hi + margin)]
        if len(sel) == 0:
            return sel
        sel = sel[voxel_downsample(sel, self.config.voxel)]
        keep = np.ones(len(sel), bool)
        mine = np.full(len(sel), np.nan)  # distance to this model, for the points near another one only
        for other, om in self.models.items():
            if other == name:
                continue
            To = priors[other]
            near = _inside(sel, To, om.lo - 0.02, om.hi + 0.02)
            if not near.any():
                continue
            idx = np.flatnonzero(near)
            todo = idx[np.isnan(mine[idx])]
            if len(todo):
                mine[todo] = m.tree.query(_to_local(sel[todo], T))[0]
            theirs, _ = om.tree.query(_to_local(sel[idx], To))
            keep[idx[theirs < mine[idx]]] = False
        sel = sel[keep]
        if len(sel) > self.config.max_points:  # seeded: the same cloud gives the same subset
            sel = sel[np.random.default_rng(len(sel)).choice(len(sel), self.config.max_points, replace=False)]
        return sel

    def _translate(self, name: str, points: np.ndarray, T_init: np.ndarray, planar: bool, steps: int = 8
                   ) -> np.ndarray:
        """Point-to-plane alignment by translation only: a large shift seen by full ICP on a mostly round
        object turns it about its axis (a cylinder's rotation is free), after which a small feature
        (a handle) can no longer pull it back."""
        m = self._aligners[name]
        T = T_init.copy()
        for _ in range(steps):
            local = _to_local(points, T)
            dist, idx = m.tree.query(local, distance_upper_bound=self.config.correspondence[0])
            ok = np.isfinite(dist)
            if ok.sum() < 3:
                break
            n, r = m.normals[idx[ok]], np.einsum("ij,ij->i", m.normals[idx[ok]], local[ok] - m.points[idx[ok]])
            shift = np.linalg.solve(n.T @ n + 1e-6 * np.eye(3), -n.T @ r)  # move the points by shift (canonical)
            world = -T[:3, :3] @ shift
            if planar:
                world -= self.plane[0] * float(self.plane[0] @ world)  # type: ignore[index]
            T[:3, 3] += world
            if np.linalg.norm(shift) < 2e-4:
                break
        return T

    def _icp(self, name: str, points: np.ndarray, T_init: np.ndarray, planar: bool
             ) -> tuple[np.ndarray, float, float]:
        cfg = self.config
        source = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
        T_world = self._translate(name, points, T_init, planar)
        criteria = _REG.ICPConvergenceCriteria(max_iteration=cfg.iterations)
        for dist in cfg.correspondence:
            est = _REG.TransformationEstimationPointToPlane(_REG.TukeyLoss(k=dist))
            # ICP maps the observed world points into the canonical frame
            result = _REG.registration_icp(source, self._targets[name], dist, invert(T_world), est, criteria)
            T_world = invert(np.asarray(result.transformation))
            if planar:
                T_world = _in_plane(T_world, T_init, self.plane[0])  # type: ignore[index]
        fitness, rmse = self._scored(name, points, T_world)  # (the projected pose's, against every sample)
        return T_world, fitness, rmse

    def _scored(self, name: str, points: np.ndarray, T_world: np.ndarray) -> tuple[float, float]:
        """The share of ``points`` within the finest correspondence distance of the model at ``T_world`` (fitness),
        and their RMS distance."""
        if len(points) == 0:
            return 0.0, np.inf
        limit = self.config.correspondence[-1]
        d, _ = self.models[name].tree.query(_to_local(points, T_world), distance_upper_bound=limit)
        inliers = d[d < limit]
        return len(inliers) / len(points), float(np.sqrt(np.mean(inliers ** 2))) if len(inliers) else np.inf

    def _fit(self, name: str, points: np.ndarray, T_start: np.ndarray, priors: dict[str, np.ndarray],
             planar: bool) -> tuple[np.ndarray, int, float, float]:
        cfg = self.config
        T, fitness, rmse, used = T_start, 0.0, np.inf, 0
        for _ in range(cfg.recrops + 1):
            own = self._own_points(name, points, T, priors, cfg.crop_margin)
            if len(own) < cfg.min_points:
                return T, len(own), 0.0, np.inf
            T_new, fitness, rmse = self._icp(name, own, T, planar)
            used = len(own)
            moved = np.linalg.norm(T_new[:3, 3] - T[:3, 3])
            T = T_new
            if moved < 0.5 * cfg.crop_margin:
                break
        return T, used, fitness, rmse

    def _recover(self, name: str, points: np.ndarray, prior: np.ndarray, priors: dict[str, np.ndarray],
                 planar: bool) -> tuple[np.ndarray, int, float, float] | None:
        """Search the plane around the last pose: score shifted copies of the model on a grid of rings by how
        many observed points lie on their surface, then fit from the best few."""
        cfg = self.config
        m = self.models[name]
        assert self.plane is not None
        normal = self.plane[0] / np.linalg.norm(self.plane[0])
        u = perpendicular(normal)
        v = np.cross(normal, u)
        centre, reach = self._recovery_sphere(name, prior)
        near = points[np.linalg.norm(points - centre, axis=1) < reach]
        near = near[~self._in_others(near)]
        near = near[voxel_downsample(near, 2 * cfg.voxel)] if len(near) else near
        if len(near) < cfg.min_points:
            return None
        step = 0.025
        shifts = [np.zeros(3)]
        for k in range(1, int(cfg.recover_radius / step) + 1):
            n = 8 * k
            shifts += [k * step * (np.cos(a) * u + np.sin(a) * v) for a in np.arange(n) * 2 * np.pi / n]
        # every shifted copy scored at once, in the prior's canonical frame: a world shift s moves the model's
        # points by R^T s there, so the observed points are compared at local - R^T s
        R = prior[:3, :3]
        local = _to_local(near, prior)
        local = local[np.all((local >= m.lo - 0.01 - cfg.recover_radius) & (local <= m.hi + 0.01 + cfg.recover_radius),
                             axis=1)]
        moved = local[None, :, :] - (np.asarray(shifts) @ R)[:, None, :]  # (S, N, 3)
        inside = np.all((moved >= m.lo - 0.01) & (moved <= m.hi + 0.01), axis=-1)
        on_surface = m.surface_grid(cfg.voxel, 2 * cfg.voxel).contains(moved) & inside
        counts, scores = inside.sum(axis=1), on_surface.sum(axis=1)
        order = [i for i in np.argsort(-scores, kind="stable") if counts[i] >= cfg.min_points // 2]
        seeds: list[int] = []
        for i in order:  # distinct places: neighbours on the grid would converge to one fit
            if len(seeds) == cfg.recover_clusters:
                break
            if all(np.linalg.norm(shifts[i] - shifts[j]) > 1.5 * step for j in seeds):
                seeds.append(int(i))
        found = []
        for i in seeds:
            T0 = prior.copy()
            T0[:3, 3] += shifts[i]
            T, used, fitness, rmse = self._fit(name, points, T0, priors, planar)
            box_centre = T[:3, :3] @ (0.5 * (m.lo + m.hi)) + T[:3, 3]
            if used >= cfg.min_points and fitness >= cfg.min_fitness and not self._in_others(box_centre[None])[0]:
                found.append((T, used, fitness, rmse))
        return max(found, key=lambda f: f[1] * f[2]) if found else None

    def _in_others(self, points: np.ndarray) -> np.ndarray:
        """Whether each point lies in the box of an untracked perceived object (``others``)."""
        inside = np.zeros(len(points), bool)
        for box in self.others:
            inside |= _inside(points, box.T_world_box, -box.half_extents, box.half_extents)
        return inside

    def _track_one(self, name: str, points: np.ndarray, priors: dict[str, np.ndarray], planar: bool,
                   score_prediction: bool = False, expected: float | None = None,
                   score_at: np.ndarray | None = None) -> TrackResult:
        cfg = self.config
        prior = priors[name]
        T, used, fitness, rmse = self._fit(name, points, prior, priors, planar)
        recovered = False
        # a held object is where the hand is (its prediction): searching the table for it makes no sense
        if (used < cfg.min_points or fitness < cfg.min_fitness) and cfg.recover_radius > 0 and planar:
            found = self._recover(name, points, prior, priors, planar)
            if found is not None and found[2] * found[1] > fitness * used:
                T, used, fitness, rmse = found
                recovered = True
        seen = used >= cfg.min_points and fitness >= cfg.min_fitness
        anchored = self._anchor_points.get(name)
        visible = fitness * used / max(expected, 1.0) / anchored if anchored and expected is not None else None
        if planar and visible is not None and visible < cfg.min_visible:
            seen = False  # mostly hidden (by the arm, the hand): what is left of it does not pin it down
        if not seen:
            return TrackResult(name, prior.copy(), False, used, fitness, rmse, visible=visible)
        if self.models[name].symmetry == "rotational":
            T = _keep_axis_rotation(T, prior)
        prior_fitness = self._fitness(name, points, prior, priors) if score_prediction and not planar else None
        reference_fitness = None
        if planar and score_at is not None and np.linalg.norm(T[:3, 3] - score_at[:3, 3]) >= SCORE_AT_MIN_MOVE:
            reference_fitness = self._scored(name, self._own_points(name, points, T, priors, cfg.crop_margin),
                                             score_at)[0]
        return TrackResult(name, T, True, used, fitness, rmse, recovered, visible, prior_fitness, reference_fitness)

    def _fitness(self, name: str, points: np.ndarray, T: np.ndarray, priors: dict[str, np.ndarray]) -> float:
        """Share of the points cropped around pose ``T`` within the finest correspondence distance of the model
        there: how well ``T`` explains what is seen."""
        own = self._own_points(name, points, T, priors, self.config.crop_margin)
        return self._scored(name, own, T)[0]
