"""eval outside on a capture written in the shared outside layout (a synthetic scene, with its body masks)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from omnimanip_cli.config import RunConfig
from omnimanip_cli.errors import BadInputError
from omnimanip_cli.evaluation.outside import evaluate_outside, manipulated_root, plan_text
from omnimanip_cli.perception.synthetic import SceneObject, SyntheticScene, box, cylinder, render_views, yaw_pose

BODY = {0: 1, 1: 33, 2: 34}  # render label (0 table, k object k-1) -> body id in the mask


def _write_capture(folder: Path, instruction: str) -> None:
    can = SceneObject("can", cylinder(0.03, 0.1), yaw_pose(0.5, -0.08, 0.0), (0.15, 0.35, 0.85))
    crate = SceneObject("crate", box(0.12, 0.1, 0.08), yaw_pose(0.62, 0.1, 0.4), (0.85, 0.2, 0.15))
    frames, labels = render_views(SyntheticScene(objects=[can, crate]), 120, 90)
    folder.mkdir(parents=True)
    for f in frames:
        Image.fromarray(f.rgb).save(folder / f"rgb_{f.name}.png")
        np.save(folder / f"depth_{f.name}.npy", np.asarray(f.depth, np.float32))
        (folder / f"cam_{f.name}.json").write_text(json.dumps({"K": np.asarray(f.K).tolist(),
                                                               "T_world_cam": np.asarray(f.T_world_cam).tolist(),
                                                               "width": f.width, "height": f.height}))
        mask = np.vectorize(BODY.get)(labels[f.name]).astype(np.int32)
        mask[np.asarray(f.depth) <= 0] = -1
        np.save(folder / f"mask_{f.name}.npy", mask)
    (folder / "instruction.txt").write_text(instruction + "\n")
    gt = {"metaworld": {"obj_pos": [[0.5, -0.08, 0.05]]},
          "bodies": [{"name": "can", "root": "can", "category": "object", "visual_aabb_world": [[0.47, -0.11, 0.0],
                                                                                                 [0.53, -0.05, 0.1]]},
                     {"name": "crate", "root": "crate", "category": "object",
                      "visual_aabb_world": [[0.55, 0.03, 0.0], [0.69, 0.17, 0.08]]}],
          "mask_legend": {"-1": {"category": "background"}, "1": {"root": "table", "category": "table"},
                          "33": {"root": "can", "category": "object"}, "34": {"root": "crate", "category": "object"}}}
    (folder / "ground_truth.json").write_text(json.dumps(gt))


def test_outside_captures_are_imported_run_and_scored(tmp_path: Path) -> None:
    _write_capture(tmp_path / "caps" / "sim" / "pick-can", "pick up the can")
    _write_capture(tmp_path / "caps" / "sim" / "juggle", "juggle the flibbertigibbet")
    result = evaluate_outside(tmp_path / "caps", RunConfig())
    by = {r["capture"]: r for r in result["records"]}
    ok = by["sim/pick-can"]
    assert ok["segment_ok"] and ok["to_canonicalize"] and ok["covers"] and ok["covered_by"] == "can"
    assert ok["mask_iou"] > 0.8 and ok["root"] == "can" and ok["obj_pos_in_view"] == 2
    assert plan_text(ok["plan"]) == "grasp(can), lift(can -> -)"
    bad = by["sim/juggle"]
    assert not bad["segment_ok"] and not bad["covers"] and "segment" in bad["error"]
    assert result["summary"] == {**result["summary"], "captures": 2, "segment_ok": 1, "to_canonicalize": 1,
                                 "covers": 1, "success": 1}


def test_a_folder_without_captures_is_bad_input(tmp_path: Path) -> None:
    with pytest.raises(BadInputError, match="no capture"):
        evaluate_outside(tmp_path, RunConfig())


def test_the_manipulated_object_is_the_body_holding_obj_pos() -> None:
    gt = {"bodies": [{"root": "drawer", "category": "object", "visual_aabb_world": [[0, 0, 0], [1, 1, 1]]},
                     {"root": "handle", "category": "object", "visual_aabb_world": [[0.4, 0.4, 0.4], [0.6, 0.6, 0.6]]},
                     {"root": "table", "category": "table", "visual_aabb_world": [[-1, -1, -1], [2, 2, 0.5]]}]}
    assert manipulated_root(gt, np.array([0.5, 0.5, 0.5])) == "handle"
    assert manipulated_root(gt, np.array([0.9, 0.9, 0.9])) == "drawer"
    assert manipulated_root(gt, np.array([3.0, 3.0, 3.0])) == "drawer"
