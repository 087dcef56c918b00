"""Stage `primitives`: interaction points and directions per task object, an ordered constraint list per
stage (paper 3.2). Backend ``reasoner``: the configured reasoner (rules, openai, replay) chooses among the
geometric candidates. Writes points.json, directions.json, constraints.json and images/ (the grids and
arrows the reasoner was shown)."""

from __future__ import annotations

import numpy as np

from omnimanip_cli.artifacts.io import read_image, write_png_atomic
from omnimanip_cli.artifacts.models import ConstraintsArtifact, PointsArtifact
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.backends import register
from omnimanip_cli.errors import BadInputError, StageFailed
from omnimanip_cli.geometry.errors import DegenerateGeometryError
from omnimanip_cli.reasoning.factory import make_reasoner
from omnimanip_cli.reasoning.primitives.extract import extract_primitives
from omnimanip_cli.stages.base import Stage, StageContext
from omnimanip_cli.stages.perceived import load_perceived, read_plan
from omnimanip_cli.viz.recorder import Recorder


@register("primitives", "reasoner")
def reasoner_backend(ctx: StageContext):  # type: ignore[no-untyped-def]
    return make_reasoner(ctx.config.reasoner, ctx.run.reasoner_dir)


class PrimitivesStage(Stage):
    name = "primitives"
    requires = ("observation", "segment", "mesh", "canonicalize")
    sections = ("primitives", "reasoner")

    def run(self, ctx: StageContext) -> None:
        cfg = ctx.config.primitives
        if cfg.backend != "reasoner":
            raise BadInputError(None, f"unknown primitives backend {cfg.backend!r} (known: reasoner)",
                                field="primitives.backend")
        plan = read_plan(ctx.run)
        scene = load_perceived(ctx.run, plan)
        reasoner = reasoner_backend(ctx)
        ctx.progress(f"primitives: {len(plan.stages)} stage(s), {ctx.config.reasoner.backend} reasoner")
        try:
            result = extract_primitives(reasoner, ctx.config.reasoner.backend, plan, scene, grid_rows=cfg.grid_size,
                                        sampling=cfg.direction_sampling, n_uniform=cfg.uniform_directions)
        except DegenerateGeometryError as e:
            raise StageFailed(f"primitives: {e}") from e
        images = ctx.out / "images"
        images.mkdir(parents=True, exist_ok=True)
        for name, image in sorted(result.images.items()):
            write_png_atomic(images / f"{name.replace(' ', '_')}.png", image)
        write_artifact(ctx.out / "points.json", result.points)
        write_artifact(ctx.out / "directions.json", result.directions)
        write_artifact(ctx.out / "constraints.json", result.constraints)

    def log(self, run: RunDir, rec: Recorder) -> None:
        folder = run.stage_dir(self.name)
        points = read_artifact(folder / "points.json", PointsArtifact)
        for obj in sorted({p.object for p in points.points}):
            mine = [p for p in points.points if p.object == obj]
            xyz = np.array([p.p_world for p in mine])
            colors = np.array([(255, 60, 60) if p.score > 0 else (160, 160, 160) for p in mine], np.uint8)
            rec.points(f"/primitives/{obj}/points", xyz, colors=colors, radius=0.004)
        constraints = read_artifact(folder / "constraints.json", ConstraintsArtifact)
        for st in constraints.stages:
            best = st.candidates[0]
            rec.text(f"/primitives/stage_{st.stage_index}/constraint", best.model_dump_json(indent=1))
        for png in sorted((folder / "images").glob("*.png")):
            rec.image(f"/primitives/images/{png.stem}", read_image(png))


STAGE = PrimitivesStage()
