"""Primitives through the openai backend against the scripted endpoint: the grid, render and arrow images and
the answer schemas reach it; a cell answer is lifted to 3D on the object; a cell off the object or outside
the grid never becomes a point."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from omnimanip_cli.artifacts.models import TaskPlanArtifact
from omnimanip_cli.errors import StageFailed
from omnimanip_cli.geometry.primitives import object_parts
from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.errors import MalformedAnswer
from omnimanip_cli.reasoning.factory import make_reasoner
from omnimanip_cli.reasoning.primitives.directions import direction_candidates
from omnimanip_cli.reasoning.primitives.extract import extract_primitives
from omnimanip_cli.reasoning.primitives.views import grid_view
from omnimanip_cli.stages.perceived import load_perceived, read_plan
from tests.reasoning.fake_endpoint import FakeChatServer, Step


@pytest.fixture
def perceived(cup_run):  # type: ignore[no-untyped-def]
    run = cup_run
    plan = read_plan(run)
    grasp_only = TaskPlanArtifact.model_validate({**plan.model_dump(by_alias=True), "stages":
                                                  [plan.stages[0].model_dump()]})
    return grasp_only, load_perceived(run, plan)


def _cells(perceived) -> tuple[str, str, list[str]]:  # type: ignore[no-untyped-def]
    plan, scene = perceived
    cup = scene.objects["cup"]
    view = grid_view(cup, scene, 8)
    assert view is not None
    on, off = None, None
    for label in view.grid.labels():
        u0, v0, u1, v1 = view.grid.cell_bounds(label)
        frac = view.on_object[v0:v1, u0:u1].mean()
        if frac > 0.9 and on is None:
            on = label
        if frac == 0.0 and off is None:
            off = label
    parts = object_parts(cup.vertices, cup.faces, open_top=cup.open_top, seed=cup.instance_id)
    keys = [d.key for d in direction_candidates(parts, "principal_axes", 14)]
    assert on is not None and off is not None
    return on, off, keys


def _script(cell: str, keys: list[str], point_id: str) -> list[Step]:
    points = {"reasoning": "the cup's side", "points": [
        {"name": "side", "view": "grid", "cell": cell, "visible": True, "candidate": None}]}
    dirs = {"directions": [{"axis_id": k, "caption": "down" if k == "-z" else "other",
                            "score": 1.0 if k == "-z" else 0.1} for k in keys]}
    cons = {"constraints": [{"kind": "grasp", "active_point": None, "active_direction": None,
                             "passive_point": point_id, "passive_direction": "cup/-z", "distance_m": 0.0,
                             "distance_along": "distance", "distance_tolerance_m": 0.02, "angle_deg": 0.0,
                             "angle_tolerance_deg": 45.0, "reason": "from above"}]}
    return [Step(content=json.dumps(x)) for x in (points, dirs, cons)]


def _user_images(body: dict) -> list[dict]:
    parts = next(m for m in body["messages"] if m["role"] == "user")["content"]
    return [p for p in parts if p["type"] == "image_url"]


def test_a_cell_answer_is_lifted_onto_the_object(perceived, fake_server: FakeChatServer,  # type: ignore[no-untyped-def]
                                                  openai_config: ReasonerConfig, tmp_path: Path) -> None:
    plan, scene = perceived
    on, _, keys = _cells(perceived)
    fake_server.script = _script(on, keys, f"cup/side_grid_{on}")
    result = extract_primitives(make_reasoner(openai_config, tmp_path), "openai", plan, scene)
    first, second, third = fake_server.received
    assert len(_user_images(first)) == 3 and first["response_format"]["json_schema"]["name"] == "ground_points"
    assert len(_user_images(second)) == 1 and second["response_format"]["json_schema"]["name"] == "caption_directions"
    assert third["response_format"]["json_schema"]["name"] == "propose_constraints"
    c = result.constraints.stages[0].candidates[0]
    assert c.passive.point == f"cup/side_grid_{on}"
    lifted = next(p for p in result.points.points if p.id == c.passive.point)
    cup = scene.objects["cup"]
    world = cup.T_world_canon[:3, :3] @ np.asarray(cup.vertices).T
    world = world.T + cup.T_world_canon[:3, 3]
    assert np.min(np.linalg.norm(world - np.asarray(lifted.p_world), axis=1)) < 0.02  # on the cup's surface
    assert lifted.visible_in == ["grid"] and lifted.score > 0


def test_a_cell_off_the_object_is_never_a_point(perceived, fake_server: FakeChatServer,  # type: ignore[no-untyped-def]
                                                openai_config: ReasonerConfig, tmp_path: Path) -> None:
    plan, scene = perceived
    _, off, keys = _cells(perceived)
    fake_server.script = _script(off, keys, "cup/centroid")
    with pytest.raises(StageFailed, match="no usable interaction point on 'cup'"):
        extract_primitives(make_reasoner(openai_config, tmp_path), "openai", plan, scene)


def test_a_cell_outside_the_grid_gets_one_repair_then_fails(perceived, fake_server: FakeChatServer,  # type: ignore[no-untyped-def]
                                                            openai_config: ReasonerConfig, tmp_path: Path) -> None:
    plan, scene = perceived
    _, _, keys = _cells(perceived)
    bad = _script("Z99", keys, "cup/centroid")[0]
    fake_server.script = [bad, bad]
    with pytest.raises(MalformedAnswer, match="Z99"):
        extract_primitives(make_reasoner(openai_config, tmp_path), "openai", plan, scene)
    assert len(fake_server.received) == 2
