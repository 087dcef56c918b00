import numpy as np

from omnimanip_cli.artifacts.models import AngleTerm, Constraint, DistanceTerm, Primitive
from omnimanip_cli.rrc.algorithm import Check, cone_directions, resample, run_rrc


def _c(i: int, v=(0.0, 0.0, 1.0)) -> Constraint:
    return Constraint(id=f"c{i}", stage_index=1, kind="axis_alignment",
                      active=Primitive(object="pen", p=[0, 0, 0], v=list(v)),
                      passive=Primitive(object="holder", p=[0, 0, 0.1], v=[0, 0, 1]),
                      distance=DistanceTerm(target=-0.03, tolerance=0.01, along="passive_direction"),
                      angle=AngleTerm(target_deg=0, tolerance_deg=10))


def test_cone_directions_lie_inside_the_cone() -> None:
    v = np.array([0.3, -0.2, 0.9])
    d = cone_directions(v, 20.0, 500, np.random.default_rng(1))
    cos = d @ (v / np.linalg.norm(v))
    assert np.all(cos >= np.cos(np.radians(20.0)) - 1e-9) and cos.min() < np.cos(np.radians(15.0))


def test_a_refine_produces_exactly_six_directions_inside_the_cone() -> None:
    out = resample(_c(0, (1.0, 0.0, 0.0)), 20.0, 6, np.random.default_rng(0))
    assert len(out) == 6
    for c in out:
        assert np.degrees(np.arccos(np.clip(np.dot(c.active.v, [1, 0, 0]), -1, 1))) <= 20.0 + 1e-6
        assert c.active.direction is None and c.id.startswith("c0-r")


def test_failure_moves_on_and_success_returns_the_candidate() -> None:
    verdicts = iter(["failure", "success"])
    result = run_rrc([_c(0), _c(1), _c(2)], lambda c, r, k, ph: Check(next(verdicts), c.id), max_initial=3,
                     max_refine=6)
    assert result.accepted is not None and result.accepted.id == "c1"
    assert [it.phase for it in result.iterations] == ["initial", "initial"]


def test_refine_switches_to_resampled_candidates_once() -> None:
    seen = []

    def checker(c, refining, k, phase):  # type: ignore[no-untyped-def]
        seen.append((c.id, refining))
        if not refining:
            return Check("refine", "tilted")
        return Check("refine" if len(seen) < 4 else "success", "ok")

    result = run_rrc([_c(0), _c(1)], checker, max_initial=2, max_refine=6)
    assert seen[0] == ("c0", False) and all(r for _, r in seen[1:])
    assert result.accepted is not None and result.accepted.id.startswith("c0-r")
    # a second refine counts as a failure of that candidate
    assert [it.check.verdict for it in result.iterations[1:3]] == ["failure", "failure"]


def test_exhausting_every_candidate_fails_with_the_last_reason() -> None:
    result = run_rrc([_c(0), _c(1), _c(2)], lambda c, r, k, ph: Check("failure", f"bad {c.id}"), max_initial=2,
                     max_refine=6)
    assert result.accepted is None and result.reason == "bad c1" and len(result.iterations) == 2


def test_an_exhausted_list_tries_the_alternatives_once_skipping_those_checked() -> None:
    asked = []

    def alternatives(c):  # type: ignore[no-untyped-def]
        asked.append(c.id)
        # c1's primitives and terms were checked in the initial phase
        return [_c(1), _c(7, (0.0, 1.0, 0.0)), _c(8, (1.0, 0.0, 0.0)), _c(9, (0.0, -1.0, 0.0))]

    result = run_rrc([_c(0), _c(1)], lambda c, r, k, ph: Check("success" if c.id == "c8" else "failure", c.id),
                     max_initial=2, max_refine=6, alternatives=alternatives, max_alternatives=2)
    assert asked == ["c0"] and result.accepted is not None and result.accepted.id == "c8"
    assert [it.phase for it in result.iterations] == ["initial", "initial", "alternatives", "alternatives"]
    failed = run_rrc([_c(0)], lambda c, r, k, ph: Check("failure", f"bad {c.id}"), max_initial=2, max_refine=6,
                     alternatives=alternatives, max_alternatives=2)
    assert failed.accepted is None and failed.reason == "bad c8" and len(failed.iterations) == 3
    assert asked == ["c0", "c0"]


def test_a_refine_in_the_points_phase_resamples_its_direction() -> None:
    def checker(c, refining, k, phase):  # type: ignore[no-untyped-def]
        if phase == "alternatives":
            return Check("refine", "tilted")
        return Check("success" if refining else "failure", c.id)

    result = run_rrc([_c(0)], checker, max_initial=1, max_refine=6, alternatives=lambda c: [_c(5, (0.0, 1.0, 0.0))])
    assert [it.phase for it in result.iterations] == ["initial", "alternatives", "refine"]
    assert result.accepted is not None and result.accepted.id.startswith("c5-r")
