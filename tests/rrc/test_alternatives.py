import numpy as np
import trimesh

from omnimanip_cli.artifacts.models import (
    AngleTerm,
    Constraint,
    DirectionsArtifact,
    DistanceTerm,
    InteractionDirection,
    Primitive,
)
from omnimanip_cli.geometry.primitives import object_parts
from omnimanip_cli.reasoning.primitives.scene import PerceivedObject
from omnimanip_cli.reasoning.rules.affordances import load_affordances
from omnimanip_cli.rrc.alternatives import (
    DirectionOption,
    direction_options,
    primitive_alternatives,
    ranked_directions,
    ranked_points,
)


def _obj(label: str, mesh: trimesh.Trimesh, open_top: bool, iid: int) -> PerceivedObject:
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    obj = PerceivedObject(label, iid, v, f, np.eye(4), np.ptp(v, axis=0), "none", open_top)
    obj.parts = object_parts(v, f, open_top=open_top, seed=iid)
    return obj


def _pen() -> PerceivedObject:
    pen = trimesh.creation.cylinder(radius=0.006, height=0.14, sections=24)
    pen.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [0, 1, 0]))
    pen.apply_translation((0, 0, 0.006))
    return _obj("pen", pen, False, 1)


def _box() -> PerceivedObject:
    box = trimesh.creation.box(extents=(0.08, 0.06, 0.05))
    box.apply_translation((0, 0, 0.025))
    return _obj("box", box, False, 2)


def _grasp(point: str, p: list[float]) -> Constraint:
    return Constraint(id="s0-c0", stage_index=0, kind="grasp",
                      active=Primitive(object=None, p=[0, 0, 0], v=[0, 0, 1]),
                      passive=Primitive(object="box", point=point, direction="box/+z", p=p, v=[0, 0, 1]),
                      distance=DistanceTerm(target=0.0, tolerance=0.02),
                      angle=AngleTerm(target_deg=0, tolerance_deg=60))


def test_a_wrong_grasp_point_gets_the_points_the_action_accepts_and_never_itself() -> None:
    box = _box()
    c = _grasp("box/end_+x", [0.04, 0.0, 0.025])
    alts = [a for a in primitive_alternatives(c, "grasp", None, box, None, load_affordances(), {}, {})
            if a.passive.point != c.passive.point]
    assert [a.passive.point for a in alts] == ["box/centroid"]  # grasp's default selector: kind:centroid
    assert np.allclose(alts[0].passive.p, box.parts.get("centroid").p, atol=1e-5)
    assert alts[0].id == "s0-c0-a0" and "passive point centroid" in alts[0].provenance
    assert alts[0].active == c.active and alts[0].passive.v == c.passive.v


def test_points_rank_by_the_reasoner_score_then_by_selector_order() -> None:
    box = _box()
    selectors = ["kind:opening_center", "kind:top_center", "kind:centroid"]
    assert [c.name for c in ranked_points(box, selectors, {}, None)] == ["top_center", "centroid"]
    assert [c.name for c in ranked_points(box, selectors, {"box/centroid": 0.85}, None)] == ["centroid", "top_center"]
    assert [c.name for c in ranked_points(box, selectors, {}, "box/top_center")] == ["centroid"]


def test_a_direction_from_the_old_point_follows_the_new_point() -> None:
    pen, box = _pen(), _box()
    tip_a = pen.parts.get("tip_a")
    c = Constraint(id="s1-c0", stage_index=1, kind="axis_alignment",
                   active=Primitive(object="pen", point="pen/tip_a", direction="pen/-x", p=tip_a.p.tolist(),
                                    v=[-1.0, 0.0, 0.0]),  # from tip_a (+x end) through the centre
                   passive=Primitive(object="box", point="box/top_center", direction="box/+z",
                                     p=box.parts.get("top_center").p.tolist(), v=[0, 0, 1]),
                   distance=DistanceTerm(target=-0.02, tolerance=0.015, along="passive_direction"),
                   angle=AngleTerm(target_deg=0, tolerance_deg=15))
    alts = primitive_alternatives(c, "insert", None, box, pen, load_affordances(), {}, {})
    by_point = {a.active.point: a for a in alts if a.active.point != "pen/tip_a"}
    assert "pen/tip_b" in by_point
    assert by_point["pen/tip_b"].active.v == [1.0, 0.0, 0.0] and by_point["pen/tip_b"].active.direction == "pen/+x"
    # the box has no other opening or top point: every alternative changes the pen's point only
    assert all(a.passive == c.passive and a.active.point != "pen/tip_a" for a in alts)
    assert [a.id for a in alts] == [f"s1-c0-a{j}" for j in range(len(alts))]


def test_the_held_object_and_the_object_it_acts_on_alternate() -> None:
    pen, box = _pen(), _box()
    c = Constraint(id="s1-c0", stage_index=1, kind="point_to_point",
                   active=Primitive(object="pen", point="pen/centroid", direction="pen/+z",
                                    p=pen.parts.get("centroid").p.tolist(), v=[0, 0, 1]),
                   passive=Primitive(object="box", point="box/end_+x", direction="box/+z", p=[0.04, 0, 0.025],
                                     v=[0, 0, 1]),
                   distance=DistanceTerm(target=0.04, tolerance=0.02, along="passive_direction"))
    alts = primitive_alternatives(c, "pour", None, box, pen, load_affordances(), {}, {})
    assert alts[0].passive.point == "box/top_center" and alts[0].active == c.active
    assert alts[1].active.point == "pen/top_center" and alts[1].passive == c.passive


def _axes(obj: PerceivedObject, scores: dict[str, float]) -> list[DirectionOption]:
    """The six signed axes as directions.json lists them, through ``direction_options`` (facts computed)."""
    axes = {"+z": (0, 0, 1), "-z": (0, 0, -1), "+x": (1, 0, 0), "-x": (-1, 0, 0), "+y": (0, 1, 0), "-y": (0, -1, 0)}
    art = DirectionsArtifact(sampling="principal_axes", directions=[
        InteractionDirection(id=f"{obj.label}/{k}", object=obj.label, instance_id=obj.instance_id, v_canon=list(v),
                             v_world=list(v), score=scores.get(k, 0.1)) for k, v in axes.items()])
    return direction_options(art, {obj.label: obj})[obj.label]


def test_directions_the_action_names_come_first_then_the_reasoner_score() -> None:
    box = _box()
    options = _axes(box, {"+x": 1.0, "-y": 0.8})  # a noisy caption ranked sideways axes first
    assert "down" in options[1].facts and "up" in options[0].facts
    ranked = ranked_directions(options, ["down", "up"], np.array([1.0, 0.0, 0.0]))
    assert [d.id for d in ranked][:3] == ["box/-z", "box/+z", "box/-y"]
    assert "box/+x" not in [d.id for d in ranked]


def test_a_wrong_approach_direction_gets_the_others_and_the_point_alternatives_interleave() -> None:
    box = _box()
    c = _grasp("box/end_+x", [0.04, 0.0, 0.025]).model_copy(update={"passive": Primitive(
        object="box", point="box/end_+x", direction="box/+x", p=[0.04, 0.0, 0.025], v=[1, 0, 0])})
    alts = primitive_alternatives(c, "grasp", None, box, None, load_affordances(), {}, {"box": _axes(box, {})})
    assert alts[0].passive.point == "box/centroid" and alts[0].passive.v == [1, 0, 0]
    assert alts[1].passive.point == "box/end_+x" and alts[1].passive.v != [1, 0, 0]
    assert len({tuple(a.passive.v) for a in alts[1:]}) == len(alts) - 1 == 5  # the five other axes, once each
