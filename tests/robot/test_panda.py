import mujoco
import numpy as np

from omnimanip_cli.robot import panda as robot


def _dh_product(q: np.ndarray) -> np.ndarray:
    """Flange pose by multiplying Craig's modified-DH transforms directly."""

    def T(a: float, d: float, alpha: float, theta: float) -> np.ndarray:
        ca, sa, ct, st = np.cos(alpha), np.sin(alpha), np.cos(theta), np.sin(theta)
        return np.array(
            [
                [ct, -st, 0.0, a],
                [st * ca, ct * ca, -sa, -d * sa],
                [st * sa, ct * sa, ca, d * ca],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )

    M = np.eye(4)
    for (a, d, alpha), theta in zip(robot.DH_PARAMS, q, strict=False):
        M = M @ T(a, d, alpha, theta)
    return M @ T(0.0, robot.FLANGE_D, 0.0, 0.0)


def test_flange_pose_matches_dh_product_at_random_configurations() -> None:
    model = mujoco.MjModel.from_xml_string(robot.robot_only_xml(with_gripper=True))
    data = mujoco.MjData(model)
    flange = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.FLANGE_BODY)
    rng = np.random.default_rng(0)
    lo, hi = np.array(robot.JOINT_LIMITS).T
    for _ in range(20):
        q = rng.uniform(lo, hi)
        for name, value in zip(robot.ARM_JOINTS, q, strict=False):
            data.qpos[model.jnt_qposadr[model.joint(name).id]] = value
        mujoco.mj_kinematics(model, data)
        expected = _dh_product(q)
        np.testing.assert_allclose(data.xpos[flange], expected[:3, 3], atol=1e-9)
        np.testing.assert_allclose(data.xmat[flange].reshape(3, 3), expected[:3, :3], atol=1e-9)


def test_joint_limits_and_tcp_offset_in_model() -> None:
    model = mujoco.MjModel.from_xml_string(robot.robot_only_xml(with_gripper=True))
    for name, (lo, hi) in zip(robot.ARM_JOINTS, robot.JOINT_LIMITS, strict=False):
        j = model.joint(name)
        assert model.jnt_limited[j.id]
        np.testing.assert_allclose(model.jnt_range[j.id], [lo, hi])
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    flange = data.body(robot.FLANGE_BODY)
    tcp = data.site(robot.TCP_SITE)
    offset = flange.xmat.reshape(3, 3).T @ (tcp.xpos - flange.xpos)
    np.testing.assert_allclose(offset, [0, 0, robot.TCP_OFFSET], atol=1e-9)
    assert 0.095 < robot.TCP_OFFSET < 0.11
