from pathlib import Path

from omnimanip_cli.artifacts.models import ARTIFACT_MODELS
from omnimanip_cli.artifacts.schemas import check_schemas, write_schemas

REPO = Path(__file__).resolve().parents[2]


def test_checked_in_schemas_match_the_models() -> None:
    assert check_schemas(REPO / "schemas") == []


def test_every_artifact_of_the_design_has_a_model() -> None:
    design = {"task", "camera", "instances", "task_plan", "meshes", "poses", "points", "directions",
              "constraints", "rrc", "plan", "execution", "manifest"}
    assert design <= set(ARTIFACT_MODELS)


def test_drift_is_detected(tmp_path: Path) -> None:
    write_schemas(tmp_path)
    assert check_schemas(tmp_path) == []
    (tmp_path / "task.v1.json").write_text("{}")
    (tmp_path / "stray.v1.json").write_text("{}")
    drift = check_schemas(tmp_path)
    assert any("task.v1.json differs" in d for d in drift) and any("stray" in d for d in drift)
