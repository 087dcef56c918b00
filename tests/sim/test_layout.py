import numpy as np
import pytest

from omnimanip_cli.sim.errors import SimError
from omnimanip_cli.sim.layout import WORKSPACE_X, WORKSPACE_Y, Layout, sample_scale


def test_placements_are_seeded_in_workspace_and_apart() -> None:
    def draw(seed: int) -> list[tuple[float, float, float]]:
        layout = Layout(np.random.default_rng(seed))
        return [(p.x, p.y, p.yaw) for p in (layout.place(0.05) for _ in range(4))]

    a, b = draw(3), draw(3)
    assert a == b and a != draw(4)
    for i, (x, y, _) in enumerate(a):
        assert WORKSPACE_X[0] <= x <= WORKSPACE_X[1] and WORKSPACE_Y[0] <= y <= WORKSPACE_Y[1]
        for x2, y2, _ in a[i + 1:]:
            assert np.hypot(x - x2, y - y2) >= 0.05 + 0.05 + 0.03 - 1e-9


def test_full_table_raises() -> None:
    layout = Layout(np.random.default_rng(0))
    with pytest.raises(SimError, match="no free spot"):
        for _ in range(50):
            layout.place(0.1, tries=50)


def test_scale_within_15_percent() -> None:
    rng = np.random.default_rng(0)
    scales = [sample_scale(rng) for _ in range(200)]
    assert 0.85 <= min(scales) and max(scales) <= 1.15
