"""The embedded checker of a candidate constraint's outcome, on the perceived geometry (no images needed):

- the constraint's terms as achieved by the placement (distance and angle errors within tolerance);
- penetration of the placed object (or the gripper's hand) into the table and the other perceived meshes;
- reachability of the implied TCP pose (IK on the project's Panda, or a reach sphere for another robot);
- a task-level test per action (pour: the spout above the opening and below the pot's top; insert: the long
  axis enters the opening inside its rim; place and fit: support under the centre; lift: clear above;
  hammer and press: over the target; articulated: the motion stays clear of the table).
A failed test whose cause is the direction (a tilt, an axis slightly off) answers refine; others failure.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

from omnimanip_cli.artifacts.models import Constraint
from omnimanip_cli.errors import StageFailed
from omnimanip_cli.geometry.constraints import evaluate, to_world
from omnimanip_cli.geometry.transforms import angle_between, apply
from omnimanip_cli.reasoning.primitives.scene import PerceivedObject, PerceivedScene
from omnimanip_cli.robot.hand import hand_mesh
from omnimanip_cli.rrc.algorithm import Check
from omnimanip_cli.rrc.outcome import HeldGrasp, Outcome, candidate_outcome

SURFACE_SAMPLES = 600
OPENING_ACTIONS = {"insert", "place", "fit", "pour"}
GRASP_HAND_PENETRATION_MM = 15.0
PRESSING_ACTIONS = {"press", "hammer", "push"}


@dataclass
class GeometricParams:
    penetration_mm: float = 4.0  # deeper than this into a mesh or the table is a collision
    reach: str = "panda"  # panda | sphere | none
    reach_radius: float = 0.85  # m, for the sphere
    table_clearance: float = 0.005  # m: an articulated motion keeps the contact this far above the table


@dataclass
class Test:
    ok: bool
    reason: str
    direction_only: bool = False  # a tilt or axis error that resampling the direction may fix


@dataclass
class StageSituation:
    """One stage as RRC sees it: its action, part and objects, and the grasp held from an earlier stage."""

    action: str
    passive: PerceivedObject
    active: PerceivedObject | None
    held: HeldGrasp | None
    prefer: str = "upright"
    part: str | None = None
    last_outcome: dict[str, np.ndarray] = field(default_factory=dict)


class _Distances:
    """Signed distances to one object's mesh (negative inside), by open3d's ray-casting scene."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray) -> None:
        import open3d as o3d

        self.scene = o3d.t.geometry.RaycastingScene()
        mesh = o3d.t.geometry.TriangleMesh()
        mesh.vertex.positions = o3d.core.Tensor(np.asarray(vertices, np.float32))
        mesh.triangle.indices = o3d.core.Tensor(np.asarray(faces, np.int32))
        self.scene.add_triangles(mesh)

    def signed(self, points: np.ndarray) -> np.ndarray:
        import open3d as o3d

        q = o3d.core.Tensor(np.asarray(points, np.float32))
        return self.scene.compute_signed_distance(q).numpy().astype(float)


def _samples(vertices: np.ndarray, faces: np.ndarray, seed: int) -> np.ndarray:
    m = trimesh.Trimesh(vertices, faces, process=False)
    pts, _ = trimesh.sample.sample_surface(m, SURFACE_SAMPLES, seed=seed)
    return np.asarray(pts, float)


class GeometricChecker:
    def __init__(self, scene: PerceivedScene, params: GeometricParams | None = None) -> None:
        self.scene = scene
        self.params = params or GeometricParams()
        self._distances: dict[str, _Distances] = {}
        self._samples: dict[str, np.ndarray] = {}
        self._ik = None
        self._hand = _samples(*hand_mesh(1.0), seed=7)

    # -- geometry helpers -------------------------------------------------------------------------
    def _all_objects(self) -> dict[str, PerceivedObject]:
        return {**self.scene.obstacles, **self.scene.objects}

    def _dist(self, name: str) -> _Distances:
        if name not in self._distances:
            o = self._all_objects()[name]
            self._distances[name] = _Distances(apply(o.T_world_canon, o.vertices), o.faces)
        return self._distances[name]

    def _canon_samples(self, o: PerceivedObject) -> np.ndarray:
        if o.label not in self._samples:
            self._samples[o.label] = _samples(o.vertices, o.faces, seed=o.instance_id)
        return self._samples[o.label]

    def _table_depth(self, pts: np.ndarray) -> float:
        n = self.scene.plane_normal / np.linalg.norm(self.scene.plane_normal)
        h = pts @ n + self.scene.plane_offset
        return float(max(0.0, -h.min()))

    def _penetration(self, pts: np.ndarray, skip: set[str], passive: PerceivedObject | None, allow_passive: float,
                     opening: tuple[np.ndarray, float, float] | None) -> tuple[float, str]:
        worst, who = self._table_depth(pts), "the table"
        for name, _o in self._all_objects().items():
            if name in skip:
                continue
            sd = self._dist(name).signed(pts)
            inside = -sd
            if passive is not None and name == passive.label:
                if opening is not None:  # points inside the opening's column do not count
                    centre, radius, rim_z = opening
                    local = pts - centre
                    up = passive.dir_to_world([0.0, 0.0, 1.0])
                    radial = np.linalg.norm(local - np.outer(local @ up, up), axis=1)
                    inside = np.where(radial < radius, 0.0, inside)
                inside = inside - allow_passive
            depth = float(np.max(inside, initial=0.0))
            if depth > worst:
                worst, who = depth, name
        return worst, who

    def _reachable(self, T_tcp: np.ndarray) -> bool:
        if self.params.reach == "none":
            return True
        if self.params.reach == "sphere":
            return float(np.linalg.norm(T_tcp[:3, 3])) <= self.params.reach_radius
        if self._ik is None:
            from omnimanip_cli.robot.ik import TcpIK
            from omnimanip_cli.robot.panda import HOME_Q

            self._ik, self._home = TcpIK(), HOME_Q.copy()
        from omnimanip_cli.robot.errors import IKError

        try:
            self._ik.solve(T_tcp, self._home)
            return True
        except IKError:
            return False

    # -- the points the stage acts on ---------------------------------------------------------------
    def _point_test(self, c: Constraint, s: StageSituation) -> Test:
        """Each chosen point is a candidate of the kind the stage needs (a handle for a handle grasp, a stick's
        end for an insertion, an opening to pour into): the affordance selectors, applied as a check. A
        point the reasoner located by a cell (no candidate) cannot be judged here."""
        from omnimanip_cli.reasoning.rules.affordances import load_affordances, selector_matches

        aff = load_affordances()
        for role, prim, obj in (("active", c.active, s.active), ("passive", c.passive, s.passive)):
            if prim.object is None or prim.point is None or obj is None or obj.parts is None:
                continue
            cand = obj.parts.get(prim.point.split("/", 1)[1])
            selectors = aff.point_selectors(s.action, role, s.part if role == "passive" else None)
            if cand is None or not selectors:
                continue
            if not any(selector_matches(sel, cand.kind, cand.name, cand.tags) for sel in selectors):
                what = s.part if role == "passive" and s.part else f"{s.action} {role}"
                return Test(False, f"{prim.point} is no {what} point (a {cand.kind})")
        return Test(True, "")

    # -- per-action task tests --------------------------------------------------------------------
    def _opening(self, c: Constraint, passive: PerceivedObject) -> tuple[np.ndarray, float, float] | None:
        parts = passive.parts
        if parts is None or c.passive.point is None or not c.passive.point.endswith("opening_center"):
            return None
        rims = [x for x in parts.candidates if x.kind == "rim"]
        centre = passive.to_world(np.asarray(c.passive.p, float))
        if not rims:
            return centre, 0.5 * float(min(passive.extents[:2])), float(centre[2])
        radius = float(np.mean([np.linalg.norm(r.p[:2] - np.asarray(c.passive.p)[:2]) for r in rims]))
        return centre, 0.9 * radius, float(centre[2])

    def _task_test(self, c: Constraint, s: StageSituation, out: Outcome) -> Test:
        action = s.action
        p = to_world(c.passive, s.passive.T_world_canon)
        if c.active.object is not None and s.active is not None:
            a = to_world(c.active, out.T_active)
            pts = apply(out.T_active, self._canon_samples(s.active))
            up = s.passive.dir_to_world([0.0, 0.0, 1.0])
            opening = self._opening(c, s.passive)
            horizontal = a.point - p.point - ((a.point - p.point) @ up) * up
            off = float(np.linalg.norm(horizontal))
            if action == "pour":
                radius = opening[1] if opening else 0.03
                top = float((pts @ up).max())
                if float(a.point @ up) > top - 0.01:
                    return Test(False, "the spout is not below the pot's top: nothing would flow out", True)
                if off > 0.8 * radius:
                    return Test(False, f"the spout is {100 * off:.1f} cm off the opening's axis (radius "
                                f"{100 * radius:.1f} cm)", False)
                return Test(True, f"spout {100 * off:.1f} cm from the opening's axis, tilted "
                            f"{np.degrees(angle_between(out.T_active[:3, 2], up)):.0f} deg")
            if action == "insert":
                radius = opening[1] if opening else 0.02
                # the stick's own long axis, not the candidate's direction (which may be any axis)
                parts = s.active.parts
                axis = a.direction if parts is None or parts.long_axis is None else \
                    out.T_active[:3, :3] @ parts.long_axis
                tilt = min(np.degrees(angle_between(axis, up)), np.degrees(angle_between(-axis, up)))
                if off > 0.7 * radius:
                    return Test(False, f"the end is {100 * off:.1f} cm off the opening's axis", False)
                if tilt > 20.0:
                    return Test(False, f"the long axis is {tilt:.0f} deg off the opening's axis", True)
                if opening is not None and float((a.point - opening[0]) @ up) > 0:
                    return Test(False, "the end does not enter the opening", False)
                return Test(True, f"the end enters {100 * off:.1f} cm off the axis, {tilt:.0f} deg tilt")
            if action in ("place", "fit"):
                centre = pts.mean(axis=0)
                h = centre - p.point - ((centre - p.point) @ up) * up
                limit = 0.015 if action == "fit" else (opening[1] if opening else 0.5 * min(s.passive.extents[:2]))
                if float(np.linalg.norm(h)) > limit:
                    return Test(False, f"the centre is {100 * np.linalg.norm(h):.1f} cm off its support", False)
                if action == "fit" and np.degrees(angle_between(out.T_active[:3, 2], up)) > 15:
                    return Test(False, "the lid is tilted on the opening", True)
                return Test(True, f"centre {100 * np.linalg.norm(h):.1f} cm from the support's axis")
            if action == "lift":
                lowest = float((pts @ up).min())
                top = float((apply(s.passive.T_world_canon, self._canon_samples(s.passive)) @ up).max())
                if lowest < top + 0.05:
                    return Test(False, f"the object is only {100 * (lowest - top):.1f} cm above the support")
                return Test(True, f"{100 * (lowest - top):.1f} cm above the support")
            if action == "hammer":
                if off > 0.015:
                    return Test(False, f"the striking face is {100 * off:.1f} cm off the target", False)
                return Test(True, f"the striking face over the target ({100 * off:.1f} cm off)")
            return Test(True, "no task test for this action")
        # gripper stages
        if out.T_end is not None:
            n = self.scene.plane_normal / np.linalg.norm(self.scene.plane_normal)
            tip = out.T_end[:3, 3] + out.T_end[:3, 2] * 0.011
            height = float(tip @ n + self.scene.plane_offset)
            if height < self.params.table_clearance:
                return Test(False, f"the motion ends {100 * height:.1f} cm above the table (into it)", False)
        return Test(True, "contact reachable" if out.T_end is None else "motion clear of the table")

    # -- the check -----------------------------------------------------------------------------------
    def check(self, c: Constraint, s: StageSituation) -> Check:
        try:
            out = candidate_outcome(c, s.passive, s.active, s.held, s.prefer)  # type: ignore[arg-type]
        except ValueError as e:
            raise StageFailed(f"rrc: {e}") from e
        measured: dict[str, float] = {}
        err = evaluate(c, out.T_active, s.passive.T_world_canon)
        measured.update(err.as_dict())
        if not err.met:
            return Check("failure", f"the placement misses the constraint ({err.as_dict()})", measured,
                         outcome=out.T_active)
        # reach first: it picks the free rotation the rest is judged on
        reachable = [T for T in out.tcp_options if self._reachable(T)]
        if out.T_end is not None:
            from omnimanip_cli.rrc.outcome import motion_end

            holding = s.held is not None and s.held.object == c.passive.object
            reachable = [T for T in reachable if self._reachable(motion_end(c, T, holding))]  # type: ignore[arg-type]
        measured["reachable_options"] = float(len(reachable))
        if not reachable:
            return Check("failure", f"no TCP pose realising it is reachable ({len(out.tcp_options)} tried)", measured,
                         outcome=out.T_active)
        T_tcp = reachable[0]
        if out.held and s.held is not None:
            out.T_active = T_tcp @ s.held.T_tcp_object
        else:
            out.T_active = T_tcp
            if c.motion is not None:
                from omnimanip_cli.rrc.outcome import motion_end

                out.T_end = motion_end(c, T_tcp, s.held is not None and s.held.object == c.passive.object)
        # penetration
        opening = self._opening(c, s.passive) if s.action in OPENING_ACTIONS else None
        # pressing actions push into the target by design; perceived meshes are a few millimetres off too
        allow = abs(c.distance.target) + 0.015 if (c.distance and s.action in PRESSING_ACTIONS) else 0.0
        if out.held and s.active is not None:
            pts = apply(out.T_active, self._canon_samples(s.active))
            # into an opening the task test judges the passive object (a perceived rim is millimetres off, and
            # a container seen from the side may get a closed top)
            skip = {s.active.label} | ({s.passive.label} if s.action in OPENING_ACTIONS else set())
            depth, who = self._penetration(pts, skip, s.passive, allow, opening)
        else:
            pts = apply(T_tcp, self._hand)
            skip = {s.passive.label} if s.action in ("grasp", "pull", "rotate") else set()
            depth, who = self._penetration(pts, skip, s.passive, allow, None)
        measured["penetration_mm"] = round(1000 * depth, 2)
        # a grasp is checked with the whole open hand at one of a few spins; solve then searches the grasp
        # itself with its clearance test, so only a deep cut refuses the constraint here
        limit = GRASP_HAND_PENETRATION_MM if s.action == "grasp" else self.params.penetration_mm
        if depth * 1000 > limit:
            return Check("failure", f"it penetrates {who} by {1000 * depth:.0f} mm", measured, outcome=out.T_active)
        test = self._point_test(c, s)
        if test.ok:
            test = self._task_test(c, s, out)
        if not test.ok:
            return Check("refine" if test.direction_only else "failure", test.reason, measured, outcome=out.T_active)
        return Check("success", test.reason, measured, outcome=out.T_active)
