import numpy as np

from omnimanip_cli.perception.symmetry import fit_rotational
from omnimanip_cli.perception.synthetic import box, cup, cylinder


def _half(mesh, n=3000):
    """The half of a surface a camera on -x would see (x < centre), like a single partial view."""
    pts = np.asarray(mesh.sample(n))
    return pts[pts[:, 0] < 0.01]


def test_a_cylinder_seen_from_one_side_is_rotational_with_the_right_axis():
    pts = _half(cylinder(0.03, 0.1)) + [0.5, 0.2, 0]
    fit = fit_rotational(pts)
    assert fit is not None and fit.spread < 0.05
    assert np.allclose(fit.center, [0.5, 0.2], atol=0.003)
    assert np.allclose(fit.radius_at(np.array([0.05])), 0.03, atol=0.003)


def test_a_box_is_not_rotational():
    fit = fit_rotational(np.asarray(box(0.06, 0.04, 0.05).sample(3000)))
    assert fit is None or fit.spread > 0.08


def test_a_cup_handle_does_not_move_the_axis():
    fit = fit_rotational(np.asarray(cup().sample(4000)))
    assert fit is not None and np.allclose(fit.center, [0, 0], atol=0.004)
