"""geometry/transforms helpers."""

from __future__ import annotations

import numpy as np
import pytest

from omnimanip_cli.geometry.transforms import perpendicular


@pytest.mark.parametrize("v", [[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.95, 0.3, 0.0], [0.2, -0.5, 0.8]])
def test_perpendicular_is_a_unit_vector_square_to_v(v: list[float]) -> None:
    v_arr = np.asarray(v) / np.linalg.norm(v)
    p = perpendicular(v_arr)
    assert np.isclose(np.linalg.norm(p), 1.0) and abs(p @ v_arr) < 1e-12
