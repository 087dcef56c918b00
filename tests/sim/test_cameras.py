import numpy as np
import pytest

from omnimanip_cli.geometry.camera import intrinsics
from omnimanip_cli.sim.cameras import CameraSpec, check_image_size, parse_size
from omnimanip_cli.sim.environment import SimEnvironment
from omnimanip_cli.sim.errors import SimConfigError
from omnimanip_cli.sim.objects import Body, SceneObject
from omnimanip_cli.sim.tasks.base import Task, TaskScene

CORNERS = [(0.36, 0.42), (0.36, -0.42), (0.70, 0.40), (0.70, -0.40), (0.52, 0.0)]


class _Blocks(Task):
    """Test-only scene: blocks with a site at the centre of each top face."""

    id = "test_blocks"
    instruction = "look at the blocks"

    def build(self, rng: np.random.Generator) -> TaskScene:
        objects = []
        for i, (x, y) in enumerate(CORNERS):
            body = Body(f"block_{i}", pos=(x, y, 0.0))
            body.box("body", (0.03, 0.03, 0.03), (0, 0, 0.03))
            body.site("top", (0, 0, 0.06))
            objects.append(SceneObject(f"block_{i}", "task", "block", body, (0.06, 0.06, 0.06)))
        return TaskScene(objects=objects, params={})

    def success(self, state, scene) -> bool:
        return False

    def oracle(self, env, gt) -> None:
        return None


def _site_error(frame, site: np.ndarray, K: np.ndarray) -> float:
    """Project a site with K, back-project the depth found there with K, measure the miss.

    Depth is read bilinearly at the sub-pixel projection, so a right K misses by well under a
    millimetre on a flat face and a wrong focal length shows as a depth read at the wrong place.
    """
    T = frame.T_world_cam
    p = T[:3, :3].T @ (site - T[:3, 3])
    u, v = (K @ (p / p[2]))[:2]
    c0, r0 = int(np.floor(u)), int(np.floor(v))
    a, b = u - c0, v - r0
    d = frame.depth
    z = float((1 - a) * (1 - b) * d[r0, c0] + a * (1 - b) * d[r0, c0 + 1]
              + (1 - a) * b * d[r0 + 1, c0] + a * b * d[r0 + 1, c0 + 1])
    point_cam = np.array([(u - K[0, 2]) * z / K[0, 0], (v - K[1, 2]) * z / K[1, 1], z])
    return float(np.linalg.norm(T[:3, :3] @ point_cam + T[:3, 3] - site))


def _max_site_distance(frame, sites: list[np.ndarray], K: np.ndarray) -> float:
    return max(_site_error(frame, s, K) for s in sites)


@pytest.fixture(scope="module")
def blocks_env() -> SimEnvironment:
    env = SimEnvironment(_Blocks(), image_size=(160, 120), azimuth_jitter_deg=0.0, cameras=("third_person",))
    env.build(0)
    return env


def test_back_projected_depth_passes_through_known_sites(blocks_env: SimEnvironment) -> None:
    frame = blocks_env.observe().cameras["third_person"]
    gt = blocks_env.ground_truth()
    sites = [gt.part_position(f"block_{i}", "top") for i in range(len(CORNERS))]
    assert frame.depth.dtype == np.float32 and frame.rgb.shape == (120, 160, 3)
    assert _max_site_distance(frame, sites, frame.K) < 0.005
    wrong = frame.K.copy()
    wrong[0, 0] *= 1.05
    wrong[1, 1] *= 1.05
    assert _max_site_distance(frame, sites, wrong) > 0.005


def test_far_plane_pixels_have_no_reading() -> None:
    env = SimEnvironment(_Blocks(), image_size=(96, 72), elevation=0.0, azimuth_jitter_deg=0.0,
                         cameras=("third_person",))
    env.build(0)
    depth = env.observe().cameras["third_person"].depth
    assert (depth == 0).any() and (depth > 0).any() and depth.max() < 20.0


def test_intrinsics_from_fovy() -> None:
    K = intrinsics(200, 100, 90.0)
    np.testing.assert_allclose(K, [[50, 0, 99.5], [0, 50, 49.5], [0, 0, 1]])


def test_camera_on_sphere_looks_at_target() -> None:
    for elevation in (0.0, 45.0, 90.0):
        spec = CameraSpec(azimuth_deg=30.0, elevation_deg=elevation, distance=1.0, target=(0.5, 0.0, 0.0))
        pos, xyaxes = spec.pose_mjcf()
        x, y = xyaxes[:3], xyaxes[3:]
        look = -np.cross(x, y)  # MuJoCo cameras look along -z
        np.testing.assert_allclose(pos + look * 1.0, [0.5, 0.0, 0.0], atol=1e-9)
        np.testing.assert_allclose(np.linalg.norm(pos - [0.5, 0, 0]), 1.0)


def test_bad_camera_parameters_are_refused() -> None:
    with pytest.raises(SimConfigError, match="elevation"):
        CameraSpec(azimuth_deg=0.0, elevation_deg=95.0)
    with pytest.raises(SimConfigError, match="elevation"):
        SimEnvironment("pick_cup_on_dish", elevation=-5.0)
    with pytest.raises(SimConfigError, match="size"):
        check_image_size((32, 480))
    with pytest.raises(SimConfigError, match="size"):
        parse_size("640by480")
    assert parse_size("96x72") == (96, 72)


def test_wrist_camera_back_projection() -> None:
    env = SimEnvironment(_Blocks(), image_size=(160, 120), azimuth_jitter_deg=0.0, cameras=("wrist",))
    env.build(0)
    frame = env.observe().cameras["wrist"]
    gt = env.ground_truth()
    visible = []
    for i in range(len(CORNERS)):
        site = gt.part_position(f"block_{i}", "top")
        p = frame.T_world_cam[:3, :3].T @ (site - frame.T_world_cam[:3, 3])
        u, v = (frame.K @ (p / p[2]))[:2]
        if p[2] > 0 and 2 <= u < 157 and 2 <= v < 117:
            visible.append(site)
    assert visible, "the wrist camera should see at least one block from the ready posture"
    assert _max_site_distance(frame, visible, frame.K) < 0.005
