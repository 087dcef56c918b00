"""A Franka Panda built from its published modified-DH kinematics, with a parallel gripper.

No downloaded assets: links are capsules along the DH segments, the hand and fingers are boxes.
Control (see ``controller.py``): one position actuator (kp) and one velocity actuator (kv, fed the
desired joint velocity) per arm joint, gravity compensation on every link; the gripper is one
force-limited position actuator on two fingers coupled by a joint equality. Values follow the
measurements in SIM-NOTES (grasps of a cup and a pen held with 2-3.5 mm slip).
"""

from __future__ import annotations

import numpy as np

from omnimanip_cli.geometry.transforms import fmt

PREFIX = "panda"

# Modified DH (Craig): (a, d, alpha) per joint, metres and radians.
DH_PARAMS: tuple[tuple[float, float, float], ...] = (
    (0.0, 0.333, 0.0),
    (0.0, 0.0, -np.pi / 2),
    (0.0, 0.316, np.pi / 2),
    (0.0825, 0.0, np.pi / 2),
    (-0.0825, 0.384, -np.pi / 2),
    (0.0, 0.0, np.pi / 2),
    (0.088, 0.0, np.pi / 2),
)
FLANGE_D = 0.107
JOINT_LIMITS: tuple[tuple[float, float], ...] = (
    (-2.8973, 2.8973),
    (-1.7628, 1.7628),
    (-2.8973, 2.8973),
    (-3.0718, -0.0698),
    (-2.8973, 2.8973),
    (-0.0175, 3.7525),
    (-2.8973, 2.8973),
)
# Ready posture: TCP at (0.30, 0, 0.45) pointing straight down, clear of the cameras' view of the table.
HOME_Q = np.array([0.0, -0.829, 0.0, -2.476, 0.0, 1.647, np.pi / 4])

KP = (4500.0, 4500.0, 4500.0, 4500.0, 2000.0, 2000.0, 2000.0)
KV = (100.0, 170.0, 140.0, 140.0, 32.0, 34.0, 29.0)
TORQUE_LIMIT = (87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0)
# Reflected rotor inertia. 0.1 on joints 1-4 let the velocity actuators (explicit under Euler) ring at
# the step rate whenever joints 1 and 3 line up (q2 = 0): the mode between them moves only link 2.
# 0.3 keeps kv * dt / inertia well under 2 there.
ARMATURE = (0.3, 0.3, 0.3, 0.3, 0.1, 0.1, 0.1)
LINK_MASS = (4.97, 0.65, 3.23, 3.59, 1.23, 1.67, 0.74)
LINK_RADIUS = (0.06, 0.06, 0.055, 0.055, 0.05, 0.045, 0.04)

FINGER_TRAVEL = 0.04  # each finger, metres
HAND_TO_FINGER = 0.0584  # finger base below the flange, along the hand's z
PAD_CENTRE = 0.045  # pad centre along the finger
PAD_HALF_SIZE = (0.01, 0.004, 0.011)  # pad box half extents: across, thickness, along the finger
TCP_OFFSET = HAND_TO_FINGER + PAD_CENTRE  # 0.1034 m past the flange, between the pads
GRIP_FORCE = 40.0
# The hand is turned -45 degrees about the flange z axis, as on the real Panda.
HAND_QUAT = (float(np.cos(-np.pi / 8)), 0.0, 0.0, float(np.sin(-np.pi / 8)))

# Names other modules read.
BASE_BODY = f"{PREFIX}/link0"
HAND_BODY = f"{PREFIX}/hand"
FLANGE_BODY = f"{PREFIX}/flange"
TCP_SITE = f"{PREFIX}/tcp"
ARM_JOINTS = tuple(f"{PREFIX}/joint{i}" for i in range(1, 8))
FINGER_JOINTS = (f"{PREFIX}/finger_left", f"{PREFIX}/finger_right")
FINGER_BODIES = (f"{PREFIX}/finger_left", f"{PREFIX}/finger_right")
PAD_GEOMS = (f"{PREFIX}/finger_left/pad", f"{PREFIX}/finger_right/pad")
POS_ACTUATORS = tuple(f"{PREFIX}/pos{i}" for i in range(1, 8))
VEL_ACTUATORS = tuple(f"{PREFIX}/vel{i}" for i in range(1, 8))
GRIPPER_ACTUATOR = f"{PREFIX}/gripper"
WRIST_CAMERA = "wrist"

# Robot geoms collide with the world (contype 1 conaffinity 1) but not with each other.
_ROBOT_COLLISION = 'contype="2" conaffinity="1"'
_LINK_RGBA = "0.93 0.93 0.95 1"
_JOINT_RGBA = "0.25 0.25 0.28 1"


def dh_child_offset(a: float, d: float, alpha: float) -> tuple[np.ndarray, np.ndarray]:
    """Position and quaternion of a DH child frame in its parent, at joint angle 0.

    Craig's T = RotX(alpha) TransX(a) RotZ(theta) TransZ(d): the origin lands at
    (a, -d sin(alpha), d cos(alpha)) and the frame is turned by alpha about x.
    """
    pos = np.array([a, -d * np.sin(alpha), d * np.cos(alpha)])
    quat = np.array([np.cos(alpha / 2.0), np.sin(alpha / 2.0), 0.0, 0.0])
    return pos, quat


def _link_geoms(index: int, child_pos: np.ndarray) -> list[str]:
    """Capsules for link ``index``: a housing around the joint axis and a segment to the next joint."""
    r = LINK_RADIUS[index - 1] if index > 0 else 0.07
    mass = LINK_MASS[index - 1] if index > 0 else 4.0
    name = f"{PREFIX}/link{index}"
    geoms = []
    collide = _ROBOT_COLLISION if index > 0 else 'contype="0" conaffinity="0"'
    # housing along the joint axis
    geoms.append(
        f'<geom name="{name}/housing" type="capsule" size="{r:.4f} 0.04" pos="0 0 0" {collide} '
        f'rgba="{_JOINT_RGBA}" mass="{mass * 0.4:.4f}"/>'
    )
    length = float(np.linalg.norm(child_pos))
    if length > 1e-6:
        geoms.append(
            f'<geom name="{name}/segment" type="capsule" fromto="0 0 0 {fmt(child_pos)}" size="{r * 0.85:.4f}" '
            f'{collide} rgba="{_LINK_RGBA}" mass="{mass * 0.6:.4f}"/>'
        )
    elif index in (1, 5):
        # links 1 and 5 extend below their joint (upper arm column, forearm)
        down = 0.2 if index == 1 else 0.24
        geoms.append(
            f'<geom name="{name}/segment" type="capsule" fromto="0 0 {-down} 0 0 -0.03" size="{r * 0.85:.4f}" '
            f'{collide} rgba="{_LINK_RGBA}" mass="{mass * 0.6:.4f}"/>'
        )
    else:
        geoms.append(
            f'<geom name="{name}/segment" type="sphere" size="{r:.4f}" {collide} rgba="{_LINK_RGBA}" '
            f'mass="{mass * 0.6:.4f}"/>'
        )
    return geoms


def _gripper_xml(indent: str) -> str:
    pad_attrs = (
        'friction="1.5 0.01 0.0001" condim="6" solref="0.004 1" solimp="0.95 0.99 0.001" '
        f'{_ROBOT_COLLISION} rgba="0.2 0.2 0.2 1" mass="0.01"'
    )
    fingers = []
    for side, sign in (("left", 1), ("right", -1)):
        fingers.append(f"""
{indent}  <body name="{PREFIX}/finger_{side}" pos="0 0 {HAND_TO_FINGER}">
{indent}    <joint name="{PREFIX}/finger_{side}" type="slide" axis="0 {sign} 0" limited="true" range="0 {FINGER_TRAVEL}"
{indent}           armature="0.01" damping="2"/>
{indent}    <geom name="{PREFIX}/finger_{side}/core" type="box" size="0.01 0.006 0.028" pos="0 {sign * 0.014} 0.028"
{indent}          {_ROBOT_COLLISION} rgba="0.9 0.9 0.92 1" mass="0.04"/>
{indent}    <geom name="{PREFIX}/finger_{side}/pad" type="box" size="{fmt(PAD_HALF_SIZE)}"
{indent}          pos="0 {sign * 0.004} {PAD_CENTRE}"
{indent}          {pad_attrs}/>
{indent}  </body>""")
    return f"""
{indent}<body name="{HAND_BODY}" pos="0 0 0" quat="{fmt(HAND_QUAT)}" gravcomp="1">
{indent}  <geom name="{PREFIX}/hand/palm" type="box" size="0.022 0.1 0.026" pos="0 0 0.03" {_ROBOT_COLLISION}
{indent}        rgba="{_LINK_RGBA}" mass="0.65"/>
{indent}  <geom name="{PREFIX}/hand/mount" type="cylinder" size="0.04 0.005" pos="0 0 0.002" {_ROBOT_COLLISION}
{indent}        rgba="{_JOINT_RGBA}" mass="0.08"/>
{indent}  <site name="{TCP_SITE}" pos="0 0 {TCP_OFFSET}" size="0.005" group="4" rgba="1 0 0 0.5"/>
{indent}  <camera name="{WRIST_CAMERA}" pos="0.065 0 0.02"
{indent}          xyaxes="0 1 0 {np.cos(0.35):.6f} 0 {np.sin(0.35):.6f}" fovy="75"/>
{''.join(fingers)}
{indent}</body>"""


def robot_body_xml(base_pos: tuple[float, float, float] = (0.0, 0.0, 0.0), with_gripper: bool = True) -> str:
    """The worldbody fragment of the arm (and gripper), nested link0 .. link7 -> flange -> hand."""
    offsets = [dh_child_offset(*p) for p in DH_PARAMS] + [(np.array([0.0, 0.0, FLANGE_D]), np.array([1.0, 0, 0, 0]))]
    lines: list[str] = [f'<body name="{BASE_BODY}" pos="{fmt(base_pos)}">']
    lines += ["  " + g for g in _link_geoms(0, offsets[0][0])]
    depth = 1
    for i in range(1, 8):
        pos, quat = offsets[i - 1]
        ind = "  " * depth
        lo, hi = JOINT_LIMITS[i - 1]
        lines.append(f'{ind}<body name="{PREFIX}/link{i}" pos="{fmt(pos)}" quat="{fmt(quat)}" gravcomp="1">')
        lines.append(
            f'{ind}  <joint name="{PREFIX}/joint{i}" type="hinge" axis="0 0 1" limited="true" range="{lo} {hi}" '
            f'armature="{ARMATURE[i - 1]}" damping="1" actuatorfrclimited="true" '
            f'actuatorfrcrange="{-TORQUE_LIMIT[i - 1]} {TORQUE_LIMIT[i - 1]}"/>'
        )
        lines += [f"{ind}  " + g for g in _link_geoms(i, offsets[i][0])]
        depth += 1
    ind = "  " * depth
    lines.append(f'{ind}<body name="{FLANGE_BODY}" pos="0 0 {FLANGE_D}" gravcomp="1">')
    if with_gripper:
        lines.append(_gripper_xml(ind + "  "))
    else:
        lines.append(f'{ind}  <site name="{TCP_SITE}" pos="0 0 {TCP_OFFSET}" quat="{fmt(HAND_QUAT)}" size="0.005"/>')
    lines.append(f"{ind}</body>")
    for d in range(depth - 1, -1, -1):
        lines.append("  " * d + "</body>")
    return "\n".join(lines)


def robot_actuators_xml() -> str:
    """Actuators: position + velocity per arm joint, one gripper position actuator."""
    lines = []
    for i in range(7):
        lo, hi = JOINT_LIMITS[i]
        lines.append(
            f'<position name="{POS_ACTUATORS[i]}" joint="{ARM_JOINTS[i]}" kp="{KP[i]}" ctrlrange="{lo} {hi}"/>'
        )
    for i in range(7):
        lines.append(f'<velocity name="{VEL_ACTUATORS[i]}" joint="{ARM_JOINTS[i]}" kv="{KV[i]}"/>')
    lines.append(
        f'<position name="{GRIPPER_ACTUATOR}" joint="{FINGER_JOINTS[0]}" kp="5000" kv="20" '
        f'ctrlrange="0 {FINGER_TRAVEL}" forcelimited="true" forcerange="{-GRIP_FORCE} {GRIP_FORCE}"/>'
    )
    return "\n".join(lines)


def robot_equality_xml() -> str:
    """The right finger mirrors the left one."""
    return (
        f'<joint name="{PREFIX}/finger_coupling" joint1="{FINGER_JOINTS[1]}" joint2="{FINGER_JOINTS[0]}" '
        'polycoef="0 1 0 0 0" solref="0.005 1"/>'
    )


def robot_only_xml(with_gripper: bool = False) -> str:
    """A model of the robot alone: what the IK solver uses (no objects, no actuators)."""
    body = robot_body_xml(with_gripper=with_gripper)
    eq = f"<equality>{robot_equality_xml()}</equality>" if with_gripper else ""
    return f"""<mujoco model="panda_ik">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
{body}
  </worldbody>
  {eq}
</mujoco>"""
