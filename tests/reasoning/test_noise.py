from __future__ import annotations

from pathlib import Path

from omnimanip_cli.reasoning.config import ReasonerConfig
from omnimanip_cli.reasoning.factory import make_reasoner
from omnimanip_cli.reasoning.noise import NoisyReasoner
from omnimanip_cli.reasoning.types import (
    AxisRef,
    CaptionDirectionsRequest,
    GridSpec,
    GroundPointsRequest,
    PointCandidateRef,
    StageRef,
)

STAGE = StageRef(index=1, action="pour", active="teapot", passive="cup")


def _points_request(i: int) -> GroundPointsRequest:
    cands = [PointCandidateRef(id=f"cup/{n}", kind=k, name=n, visible=True, cells={"grid": "B2"})
             for n, k in (("opening_center", "opening_center"), ("top_center", "top_center"), ("centroid", "centroid"),
                          ("rim_1", "rim"))]
    return GroundPointsRequest(instruction=f"pour tea into the cup {i}", stage=STAGE, object="cup", role="passive",
                               grid=GridSpec(rows=8, cols=8), views=["grid"], candidates=cands)


def test_noise_is_off_by_default(tmp_path: Path) -> None:
    assert not isinstance(make_reasoner(ReasonerConfig(), tmp_path), NoisyReasoner)
    assert isinstance(make_reasoner(ReasonerConfig(noise=0.3), tmp_path), NoisyReasoner)


def test_noise_corrupts_about_p_of_the_answers_the_same_way_per_seed(tmp_path: Path) -> None:
    def firsts(seed: int) -> list[str | None]:
        r = make_reasoner(ReasonerConfig(noise=0.3, noise_seed=seed), tmp_path)
        return [r.ground_points(_points_request(i)).points[0].candidate for i in range(60)]

    a, b, c = firsts(1), firsts(1), firsts(2)
    assert a == b and a != c
    wrong = sum(x != "cup/opening_center" for x in a)
    assert 8 <= wrong <= 32  # about 30 percent of 60


def test_noise_permutes_direction_scores() -> None:
    clean = make_reasoner(ReasonerConfig(), None)
    noisy = NoisyReasoner(clean, 1.0, seed=0)
    req = CaptionDirectionsRequest(instruction="pour tea", stage=STAGE, object="teapot",
                                   axes=[AxisRef(axis_id=k, color="red", towards=f) for k, f in
                                         (("+z", ["up"]), ("-z", ["down"]), ("+x", ["towards:spout_tip"]))])
    before = {d.axis_id: d.score for d in clean.caption_directions(req).directions}
    after = {d.axis_id: d.score for d in noisy.caption_directions(req).directions}
    assert sorted(before.values()) == sorted(after.values()) and before != after and noisy.corrupted == 1
