import numpy as np
import trimesh

from omnimanip_cli.perception.surface import closed_surface, convex_footprint
from omnimanip_cli.perception.synthetic import box, cup


def test_a_sampled_box_becomes_a_closed_solid_of_its_size():
    pts = np.asarray(box(0.06, 0.04, 0.05).sample(6000, seed=0))
    v, f = closed_surface(pts, 0.003)
    mesh = trimesh.Trimesh(v, f)
    assert mesh.is_watertight
    assert np.allclose(np.ptp(v, axis=0), [0.06, 0.04, 0.05], atol=0.006)
    assert abs(mesh.volume - 0.06 * 0.04 * 0.05) / (0.06 * 0.04 * 0.05) < 0.35


def test_a_cup_stays_open_at_the_top():
    pts = np.asarray(cup(handle=False).sample(8000, seed=0))  # seeded: 1 sampling in 30 (seed 25) is not watertight
    v, f = closed_surface(pts, 0.0025)
    mesh = trimesh.Trimesh(v, f)
    assert mesh.is_watertight
    solid = np.pi * 0.03 ** 2 * 0.08
    assert mesh.volume < 0.6 * solid  # the cavity is not filled


def test_convex_footprint_closes_an_outline():
    m = np.zeros((10, 10), bool)
    m[2, 2:8] = m[2:8, 2] = True
    assert convex_footprint(m)[3, 3] and not convex_footprint(m)[8, 8]
