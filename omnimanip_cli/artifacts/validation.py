"""`omnimanip validate`: every JSON artifact against its model, the observation's arrays, stage files."""

from __future__ import annotations

from omnimanip_cli.artifacts.io import read_json, read_npz, read_ply
from omnimanip_cli.artifacts.observation import read_observation
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import model_for, parse_artifact
from omnimanip_cli.errors import BadInputError


def validate_run(run: RunDir) -> list[str]:
    """Relative paths of the artifacts checked; raises on the first invalid one."""
    run.require_observation()
    read_observation(run.root)
    checked: list[str] = []
    for path in sorted(run.root.rglob("*")):
        rel = path.relative_to(run.root)
        if not path.is_file() or any(p.startswith(".") for p in rel.parts):
            continue
        if path.suffix == ".json":
            data = read_json(path)
            model = model_for(data)
            if model is None:
                if {"reasoner", "sim"} & set(rel.parts[:-1]):
                    continue  # cache records and simulator files (also of a re-plan's run) have no artifact schema
                found = data.get("schema") if isinstance(data, dict) else None
                raise BadInputError(path, f"unknown artifact schema {found!r}", field="schema")
            parse_artifact(data, model, path)
        elif path.suffix == ".ply":
            read_ply(path)
        elif path.suffix == ".npz" and "observation" not in rel.parts[:-1]:
            import numpy as np

            try:
                with np.load(path, allow_pickle=False) as z:
                    keys = list(z.files)
            except Exception as e:
                raise BadInputError(path, f"cannot read NPZ ({e})") from e
            for k in keys:
                read_npz(path, k)
        else:
            continue
        checked.append(rel.as_posix())
    return checked
