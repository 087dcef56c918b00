"""The MJCF of a whole scene: physics options, table, lights, robot, task objects, cameras."""

from __future__ import annotations

from omnimanip_cli.geometry.transforms import fmt
from omnimanip_cli.robot import panda as robot
from omnimanip_cli.sim.cameras import THIRD_PERSON, CameraSpec
from omnimanip_cli.sim.tasks.base import TaskScene

TABLE_TOP_Z = 0.0
TABLE_HALF = (0.65, 0.8, 0.025)
TABLE_CENTER_XY = (0.45, 0.0)

# Measured in SIM-NOTES: elliptic cones with a high impratio hold grasps; Euler at 2 ms.
_OPTIONS = (
    '<option timestep="0.002" integrator="Euler" cone="elliptic" impratio="100">'
    # Both flags are MuJoCo 4.x defaults, set explicitly so that 3.2 collides the same way:
    # multiccd: flat-on-flat contacts (cup base on dish) need several contact points;
    # nativeccd: 3.2 collides convex pairs with libccd by default, which gave a flat cylinder end on a
    # flat cylinder face (the pen tip on the holder floor) a single contact with a sideways normal:
    # the pen sank 9 mm through the floor and slid out under the wall. Native CCD is 4.x's only path.
    '<flag multiccd="enable" nativeccd="enable"/></option>'
)


def _table_xml() -> str:
    hx, hy, hz = TABLE_HALF
    cx, cy = TABLE_CENTER_XY
    legs = []
    for i, (sx, sy) in enumerate(((1, 1), (1, -1), (-1, 1), (-1, -1))):
        legs.append(
            f'<geom name="table/leg_{i}" type="box" size="0.03 0.03 0.36" '
            f'pos="{fmt([cx + sx * (hx - 0.05), cy + sy * (hy - 0.05), -0.41])}" rgba="0.35 0.25 0.18 1" '
            'contype="0" conaffinity="0"/>'
        )
    return "\n".join(
        [
            f'<body name="table" pos="{fmt([cx, cy, TABLE_TOP_Z - hz])}">',
            f'  <geom name="table/top" type="box" size="{fmt(TABLE_HALF)}" material="table"'
            ' friction="0.8 0.005 0.0001"/>',
            "</body>",
            *legs,
        ]
    )


def scene_xml(scene: TaskScene, third_person: CameraSpec, image_size: tuple[int, int]) -> str:
    """The complete MJCF string of one scene (compile with ``mujoco.MjModel.from_xml_string``)."""
    width, height = image_size
    objects = "\n".join(obj.body.to_xml(4) for obj in scene.objects)
    # fixed bases with moving children: MuJoCo's parent-child filter skips parents welded to the world
    excludes = "".join(f'<exclude body1="{a}" body2="{b}"/>' for obj in scene.objects
                       for a, b in obj.body.contact_excludes())
    extra = scene.extra_xml
    cam_pos, cam_xyaxes = third_person.pose_mjcf()
    return f"""<mujoco model="omnimanip_sim">
  <compiler angle="radian" autolimits="true"/>
  {_OPTIONS}
  <size memory="64M"/>
  <visual>
    <global offwidth="{max(width, 640)}" offheight="{max(height, 480)}"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.25 0.25 0.25" specular="0.05 0.05 0.05"/>
    <map znear="0.01" zfar="50"/>
  </visual>
  <asset>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.42 0.44 0.46" rgb2="0.36 0.38 0.40"
             width="256" height="256"/>
    <material name="floor" texture="floor" texrepeat="6 6"/>
    <material name="table" rgba="0.78 0.70 0.58 1" specular="0.1"/>
    {extra.get("asset", "")}
  </asset>
  <worldbody>
    <light name="key" pos="0.6 -0.6 2.0" dir="-0.1 0.3 -1" diffuse="0.35 0.35 0.35" castshadow="false"/>
    <light name="fill" pos="1.2 0.8 1.6" dir="-0.5 -0.4 -1" diffuse="0.15 0.15 0.15" castshadow="false"/>
    <geom name="floor" type="plane" size="4 4 0.1" pos="0 0 -0.77" material="floor" contype="0" conaffinity="0"/>
{_table_xml()}
    <camera name="{THIRD_PERSON}" pos="{fmt(cam_pos)}" xyaxes="{fmt(cam_xyaxes)}" fovy="{third_person.fovy_deg:.6g}"/>
{robot.robot_body_xml()}
{objects}
    {extra.get("worldbody", "")}
  </worldbody>
  <equality>
    {robot.robot_equality_xml()}
    {extra.get("equality", "")}
  </equality>
  <contact>
    <exclude body1="{robot.BASE_BODY}" body2="{robot.PREFIX}/link1"/>
    {excludes}
    {extra.get("contact", "")}
  </contact>
  <tendon>{extra.get("tendon", "")}</tendon>
  <actuator>
{robot.robot_actuators_xml()}
    {extra.get("actuator", "")}
  </actuator>
  <sensor>{extra.get("sensor", "")}</sensor>
</mujoco>"""
