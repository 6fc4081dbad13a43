"""The mobile manipulator as one generated URDF: a holonomic base (x, y, yaw), a camera mast, a Panda.

Use ``robot_urdf_path`` to get the file to load; it is written once into a cache folder. The base
is three virtual joints on a fixed root, because a free-floating base held by a constraint sags and
loses grasps.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import pybullet_data

from handlebt.sim.urdf_cache import cached_urdf

ARM_MOUNT = (0.12, 0.0, 0.25)  # Panda base on the platform, in the base frame
CAMERA_MOUNT = (-0.05, 0.0, 1.30)  # head camera on the mast, in the base frame
CAMERA_PITCH = 0.50  # rad, looking down
BASE_SIZE = (0.55, 0.50, 0.25)  # m: the platform's box (length, width, height), centred on the base frame's x-y


def _panda_body() -> str:
    folder = Path(pybullet_data.getDataPath()) / "franka_panda"
    text = (folder / "panda.urdf").read_text()
    body = text[text.index("<robot"):]
    body = body[body.index(">") + 1: body.rindex("</robot>")]
    return body.replace("package://meshes/", f"{folder / 'meshes'}/")


def _virtual_link(name: str) -> str:
    return (f'<link name="{name}"><inertial><mass value="1.0"/>'
            f'<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>')


def robot_urdf() -> str:
    ax, ay, az = ARM_MOUNT
    cx, cy, cz = CAMERA_MOUNT
    bl, bw, bh = BASE_SIZE
    return f"""<?xml version="1.0"?>
<robot name="handlebt_mobile_manipulator">
  <material name="base_grey"><color rgba="0.25 0.27 0.30 1"/></material>
  <link name="world_root"><inertial><mass value="0"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  {_virtual_link("base_x_link")}
  {_virtual_link("base_y_link")}
  <joint name="base_x" type="prismatic">
    <parent link="world_root"/><child link="base_x_link"/><axis xyz="1 0 0"/>
    <limit lower="-20" upper="20" effort="5000" velocity="1.0"/>
  </joint>
  <joint name="base_y" type="prismatic">
    <parent link="base_x_link"/><child link="base_y_link"/><axis xyz="0 1 0"/>
    <limit lower="-20" upper="20" effort="5000" velocity="1.0"/>
  </joint>
  <joint name="base_yaw" type="continuous">
    <parent link="base_y_link"/><child link="base_link"/><axis xyz="0 0 1"/>
    <limit effort="5000" velocity="1.5"/>
  </joint>
  <link name="base_link">
    <inertial><origin xyz="0 0 0.15"/><mass value="40"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <visual><origin xyz="0 0 {bh / 2}"/><geometry><box size="{bl} {bw} {bh}"/></geometry>
      <material name="base_grey"/></visual>
    <collision><origin xyz="0 0 {bh / 2}"/><geometry><box size="{bl} {bw} {bh}"/></geometry></collision>
    <visual><origin xyz="{cx} 0 {(0.25 + cz) / 2}"/><geometry><cylinder radius="0.03" length="{cz - 0.25}"/></geometry>
      <material name="base_grey"/></visual>
  </link>
  <link name="head_camera">
    <inertial><mass value="0.1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><geometry><box size="0.04 0.12 0.04"/></geometry><material name="base_grey"/></visual>
  </link>
  <joint name="head_camera_mount" type="fixed">
    <parent link="base_link"/><child link="head_camera"/>
    <origin xyz="{cx} {cy} {cz}" rpy="0 {CAMERA_PITCH} 0"/>
  </joint>
  <joint name="arm_mount" type="fixed">
    <parent link="base_link"/><child link="panda_link0"/><origin xyz="{ax} {ay} {az}" rpy="0 0 0"/>
  </joint>
  {_panda_body()}
</robot>
"""


@cache
def robot_urdf_path() -> str:
    return cached_urdf(robot_urdf(), "mobile_manipulator")
