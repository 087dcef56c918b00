"""The sensor model: D435-class figures, seeded, and the artefacts it claims."""

from __future__ import annotations

import numpy as np
import pytest

from omnimanip_cli.environment.protocol import CameraFrame
from omnimanip_cli.geometry.camera import intrinsics
from omnimanip_cli.sim.depth_noise import (
    HEAVY,
    REALSENSE,
    apply_noise,
    noisy_depth,
    occlusion_shadow,
)
from omnimanip_cli.sim.errors import SimConfigError


def _frame(depth: np.ndarray, name: str = "cam") -> CameraFrame:
    h, w = depth.shape
    rgb = np.full((h, w, 3), 128, np.uint8)
    return CameraFrame(name=name, rgb=rgb, depth=depth.astype(np.float32), K=intrinsics(w, h, 45.0),
                       T_world_cam=np.eye(4))


def test_axial_noise_follows_published_d435_figures():
    assert 0.001 <= REALSENSE.axial_sigma(0.5) <= 0.002 or REALSENSE.axial_sigma(0.5) == pytest.approx(0.001, abs=2e-4)
    assert 0.003 <= REALSENSE.axial_sigma(1.0) <= 0.005
    assert HEAVY.axial_sigma(1.0) == pytest.approx(2 * REALSENSE.axial_sigma(1.0))


@pytest.mark.parametrize("z", [0.5, 1.0])
def test_noise_on_a_wall_has_the_modelled_spread_and_1mm_steps(z):
    depth = np.full((240, 320), z, np.float32)
    out = noisy_depth(depth, intrinsics(320, 240, 45.0), REALSENSE, np.random.default_rng(0))
    valid = out > 0
    assert valid.mean() > 0.95
    assert np.std(out[valid] - z) == pytest.approx(REALSENSE.axial_sigma(z), rel=0.25)
    assert np.allclose(np.round(out[valid] * 1000), out[valid] * 1000, atol=1e-3)


def test_same_seed_same_noise_other_seed_other_noise():
    f = _frame(np.full((60, 80), 0.8))
    a, b, c = apply_noise(f, "realsense", 3), apply_noise(f, "realsense", 3), apply_noise(f, "realsense", 4)
    assert np.array_equal(a.depth, b.depth) and np.array_equal(a.rgb, b.rgb)
    assert not np.array_equal(a.depth, c.depth)
    assert apply_noise(f, "none", 3) is f
    with pytest.raises(SimConfigError):
        apply_noise(f, "bogus", 3)


def test_a_near_object_casts_an_invalid_band_on_its_left_and_edges_lose_readings():
    depth = np.full((60, 80), 1.2, np.float32)
    depth[20:40, 40:60] = 0.8  # a box in front of a wall
    shadow = occlusion_shadow(depth, intrinsics(80, 60, 45.0)[0, 0] * REALSENSE.baseline_m)
    cols = np.flatnonzero(shadow[30])
    assert len(cols) > 0 and cols.max() < 40 and cols.min() >= 35  # left of the box, on the wall
    heavy = noisy_depth(depth, intrinsics(80, 60, 45.0), HEAVY, np.random.default_rng(1))
    assert (heavy[30, cols] == 0).all()  # the band has no reading


def test_a_floor_seen_edge_on_loses_readings_a_floor_seen_from_above_keeps_them():
    K = intrinsics(160, 120, 45.0)
    v = np.arange(120, dtype=np.float64)[:, None]
    with np.errstate(divide="ignore"):  # a level camera 10 cm above a floor: rows below the horizon
        edge_on = np.repeat(np.where(v - K[1, 2] > 0.5, 0.1 * K[1, 1] / (v - K[1, 2]), 0.0), 160, axis=1)
    out = noisy_depth(edge_on.astype(np.float32), K, REALSENSE, np.random.default_rng(0))
    assert (out[62:66] == 0).mean() > 0.6 and (out[110:] == 0).mean() < 0.05  # 88 deg vs 70 deg incidence
    from_above = noisy_depth(np.full((120, 160), 0.9, np.float32), K, REALSENSE, np.random.default_rng(0))
    assert (from_above == 0).mean() < 0.05


def test_rgb_noise_is_mild():
    f = _frame(np.full((60, 80), 0.8))
    out = apply_noise(f, "realsense", 0).rgb.astype(float)
    assert 1.0 < np.std(out - 128) < 4.0
