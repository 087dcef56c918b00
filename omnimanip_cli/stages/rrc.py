"""Stage `rrc`: Resample, Render, Check (paper 3.3, Algorithm 1) over each stage's constraint list.

Backends (``rrc.backend``): ``geometric`` (the embedded checker on the perceived meshes) and ``vlm`` (the same
placement and physical checks, then the reasoner judges the renders). ``rrc.enabled: false`` takes each
stage's top candidate unchecked (open-loop planning). Writes rrc.json (every iteration, the accepted
constraint and its outcome pose per stage) and renders/; a stage whose candidates are exhausted fails with
exit 1 and its log kept.
"""

from __future__ import annotations

import numpy as np

from omnimanip_cli.artifacts.io import read_image, write_png_atomic
from omnimanip_cli.artifacts.models import ConstraintsArtifact, DirectionsArtifact, PointsArtifact, RRCArtifact
from omnimanip_cli.artifacts.rundir import RunDir
from omnimanip_cli.artifacts.store import read_artifact, write_artifact
from omnimanip_cli.backends import register
from omnimanip_cli.errors import BadInputError, StageFailed
from omnimanip_cli.reasoning.factory import make_reasoner
from omnimanip_cli.reasoning.primitives.candidates import ensure_parts
from omnimanip_cli.reasoning.rules.affordances import load_affordances
from omnimanip_cli.rrc.alternatives import direction_options
from omnimanip_cli.rrc.geometric import GeometricChecker, GeometricParams
from omnimanip_cli.rrc.plan import PlanningSettings, plan_stages, rrc_artifact
from omnimanip_cli.rrc.renders import OutcomeRenderer
from omnimanip_cli.rrc.vlm import VlmJudge
from omnimanip_cli.stages.base import Stage, StageContext
from omnimanip_cli.stages.perceived import load_perceived, read_plan
from omnimanip_cli.viz.recorder import Recorder


@register("rrc", "geometric")
def geometric_backend(ctx: StageContext, plan):  # type: ignore[no-untyped-def]
    return None


@register("rrc", "vlm")
def vlm_backend(ctx: StageContext, plan):  # type: ignore[no-untyped-def]
    return VlmJudge(make_reasoner(ctx.config.reasoner, ctx.run.reasoner_dir), plan)


class RRCStage(Stage):
    name = "rrc"
    requires = ("observation", "segment", "mesh", "canonicalize", "primitives")
    sections = ("rrc", "reasoner")

    def run(self, ctx: StageContext) -> None:
        cfg = ctx.config.rrc
        backends = {"geometric": geometric_backend, "vlm": vlm_backend}
        if cfg.backend not in backends:
            raise BadInputError(None, f"unknown rrc backend {cfg.backend!r} (known: {', '.join(backends)})",
                                field="rrc.backend")
        plan = read_plan(ctx.run)
        constraints = read_artifact(ctx.run.stage_dir("primitives") / "constraints.json", ConstraintsArtifact)
        scene = load_perceived(ctx.run, plan)
        for obj in scene.objects.values():
            ensure_parts(obj)  # the candidates the constraints name (openings, sticks) for the checks
        g = cfg.geometric
        checker = GeometricChecker(scene, GeometricParams(penetration_mm=g.penetration_mm, reach=g.reach,
                                                          reach_radius=g.reach_radius))
        judge = backends[cfg.backend](ctx, plan)
        camera = max(scene.frames.values(), key=lambda f: int((scene.masks[f.name] > 0).sum()))
        renderer = OutcomeRenderer(scene, camera) if (cfg.render or judge is not None) else None
        aff = load_affordances()
        settings = PlanningSettings(cfg.enabled, cfg.max_initial, cfg.max_refine, cfg.refine_samples, cfg.cone_deg,
                                    cfg.seed, cfg.resample_primitives, cfg.max_alternatives)
        folder = ctx.run.stage_dir("primitives")
        scores = {p.id: p.score for p in read_artifact(folder / "points.json", PointsArtifact).points}
        directions = direction_options(read_artifact(folder / "directions.json", DirectionsArtifact), scene.objects)
        try:
            records, images, failure = plan_stages(plan, constraints, scene, checker, renderer, settings,
                                                   aff.placement, judge, aff, scores, directions)
        finally:
            if renderer is not None:
                renderer.close()
        for rel, img in images.items():
            (ctx.out / rel).parent.mkdir(parents=True, exist_ok=True)
            write_png_atomic(ctx.out / rel, img)
        write_artifact(ctx.out / "rrc.json", rrc_artifact(records, cfg.backend, cfg.enabled))
        if failure is not None:
            raise StageFailed(f"rrc: {failure} (every iteration is in rrc/rrc.json)", keep_outputs=True)

    def log(self, run: RunDir, rec: Recorder) -> None:
        folder = run.stage_dir(self.name)
        art = read_artifact(folder / "rrc.json", RRCArtifact)
        for st in art.stages:
            for it in st.iterations:
                rec.text(f"/rrc/stage_{st.stage_index}/iteration_{it.k:02d}",
                         f"{it.phase} {it.candidate.id}: **{it.verdict}** {it.reason}")
                for r in it.renders:
                    path = run.root / r
                    if path.is_file():
                        rec.image(f"/rrc/stage_{st.stage_index}/iteration_{it.k:02d}/{path.stem.split('_')[-1]}",
                                  read_image(path))
            if st.T_world_active is not None:
                rec.frame(f"/rrc/stage_{st.stage_index}/outcome", np.asarray(st.T_world_active), length=0.06)


STAGE = RRCStage()
