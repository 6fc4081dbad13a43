"""A world's bodies written as one MuJoCo model (MJCF): the robot and the scene, link by link, as loaded.

Use ``mjcf_model`` to turn the bodies of a PyBullet client (the robot's URDF and the scene's, loaded from the
same declarations as every world's) into the MJCF text of a MuJoCo model of the same links, joints, masses,
inertias, collision and visual shapes, colours and frictions (``handlebt.sim.mujoco_world`` does). The URDF
is parsed once, by PyBullet's loader, so that both engines start from one reading of every file; what moves
them from then on, their contacts, solvers and renderers, are each engine's own.

Each MuJoCo body's frame is its link's URDF frame, so a pose read in one engine is the same link's in the other.
Every geom is named ``b{body}l{link}g{index}`` (visual geoms ``v{index}``), which says whose it is: the
segmentation's labels and the referee's contacts are read back through ``GeomOwner``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

import numpy as np
from scipy.spatial.transform import Rotation

from handlebt.sim.bullet import p

ROBOT_GROUP, WORLD_GROUP, FLOOR_GROUP = 2, 4, 1
"""Collision bits: the robot's links touch the scene and not each other (PyBullet loads a URDF without
self-collision); a scene's links touch the robot, not each other's (a drawer slides within its carcass, as in
PyBullet); the floor touches the scene, not the robot's base, which the virtual joints carry above it."""
COLLISION, VISUAL = 3, 1  # geom groups: MuJoCo's renderer draws groups 0-2 only, so collision shapes stay unseen
CONTACT_SOLREF = (0.005, 1.0)
CONTACT_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)
"""MuJoCo's contacts are soft; at its default (a 20 ms time constant) a 40 N grip sinks millimetres into a bar and
rolls off it. These make them as stiff as the step allows (a time constant of two steps), rigid within 1 mm."""
JOINT_TYPES = {p.JOINT_REVOLUTE: "hinge", p.JOINT_PRISMATIC: "slide"}


@dataclass(frozen=True)
class GeomOwner:
    """Whose geom a MuJoCo geom is: the PyBullet body and link it mirrors (-1: the base)."""

    body: int
    link: int
    visual: bool


def owner_of(geom_name: str) -> GeomOwner | None:
    """The owner a geom's name says (``b3l-1g0``: body 3, its base, collision shape 0); None for others."""
    if not geom_name.startswith("b") or "l" not in geom_name:
        return None
    body, rest = geom_name[1:].split("l", 1)
    kind = "v" if "v" in rest else "g"
    link = rest.split(kind, 1)[0]
    return GeomOwner(int(body), int(link), kind == "v")


def body_name(body: int, link: int) -> str:
    return f"b{body}l{link}"


def _frame(position, quaternion) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = Rotation.from_quat(quaternion).as_matrix()
    out[:3, 3] = position
    return out


def _pose_attrs(transform: np.ndarray) -> str:
    x, y, z, w = Rotation.from_matrix(transform[:3, :3]).as_quat()
    t = transform[:3, 3]
    return f'pos="{t[0]:.6g} {t[1]:.6g} {t[2]:.6g}" quat="{w:.8g} {x:.8g} {y:.8g} {z:.8g}"'


def _numbers(values) -> str:
    return " ".join(f"{float(v):.6g}" for v in values)


class _Writer:
    """Collects the mesh assets the bodies' shapes use, each file and scale once."""

    def __init__(self, client: int):
        self.client = client
        self.meshes: dict[tuple[str, tuple[float, ...]], str] = {}

    def mesh(self, filename: str, scale) -> str:
        key = (filename, tuple(round(float(s), 6) for s in scale))
        if key not in self.meshes:
            self.meshes[key] = f"mesh{len(self.meshes)}"
        return self.meshes[key]

    def assets(self) -> str:
        return "".join(f"<mesh name={quoteattr(name)} file={quoteattr(file)} scale=\"{_numbers(scale)}\"/>"
                       for (file, scale), name in self.meshes.items())

    def shape(self, kind: int, dims, filename: str) -> str | None:
        """The MJCF type and size of a PyBullet shape; None for a shape MuJoCo is not given (a plane)."""
        if kind == p.GEOM_BOX:
            return f'type="box" size="{_numbers(np.asarray(dims[:3]) / 2)}"'
        if kind == p.GEOM_SPHERE:
            return f'type="sphere" size="{float(dims[0]):.6g}"'
        if kind == p.GEOM_CYLINDER:  # (length, radius)
            return f'type="cylinder" size="{float(dims[1]):.6g} {float(dims[0]) / 2:.6g}"'
        if kind == p.GEOM_CAPSULE:
            return f'type="capsule" size="{float(dims[1]):.6g} {float(dims[0]) / 2:.6g}"'
        if kind == p.GEOM_MESH:
            return f'type="mesh" mesh="{self.mesh(filename, dims[:3])}"'
        return None


def _link_frames(client: int, body: int) -> dict[int, np.ndarray]:
    """Each link's URDF frame in the world (-1: the base's), as the body stands now."""
    position, orientation = p.getBasePositionAndOrientation(body, physicsClientId=client)
    dynamics = p.getDynamicsInfo(body, -1, physicsClientId=client)
    frames = {-1: _frame(position, orientation) @ np.linalg.inv(_frame(dynamics[3], dynamics[4]))}
    for j in range(p.getNumJoints(body, physicsClientId=client)):
        state = p.getLinkState(body, j, computeForwardKinematics=True, physicsClientId=client)
        frames[j] = _frame(state[4], state[5])
    return frames


def mirror_body(writer: _Writer, body: int, group: int, free: bool = False, inside: dict[int, str] | None = None,
                priority: int = 0, gravcomp: bool = False) -> str:
    """The MJCF of one PyBullet body and every link of it, posed as it stands (its joints should be at 0), with
    ``inside``'s text added to the links it names (a camera, a site); ``gravcomp``: its motors carry its weight
    (MuJoCo's gravity compensation, counted in its actuators' forces, as a robot's controller does)."""
    inside = inside or {}
    client = writer.client
    frames = _link_frames(client, body)
    count = p.getNumJoints(body, physicsClientId=client)
    children: dict[int, list[int]] = {}
    for j in range(count):
        children.setdefault(p.getJointInfo(body, j, physicsClientId=client)[16], []).append(j)
    collision: dict[int, list] = {}
    for data in p.getCollisionShapeData(body, -1, physicsClientId=client):
        collision.setdefault(-1, []).append(data)
    for j in range(count):
        collision[j] = list(p.getCollisionShapeData(body, j, physicsClientId=client))
    visual: dict[int, list] = {}
    for data in p.getVisualShapeData(body, physicsClientId=client):
        visual.setdefault(int(data[1]), []).append(data)

    def link_xml(link: int, parent_frame: np.ndarray) -> str:
        frame = frames[link]
        dynamics = p.getDynamicsInfo(body, link, physicsClientId=client)
        mass, friction = float(dynamics[0]), float(dynamics[1])
        out = (f"<body name={quoteattr(body_name(body, link))} {_pose_attrs(np.linalg.inv(parent_frame) @ frame)}"
               + (' gravcomp="1">' if gravcomp else ">"))
        if link >= 0:
            info = p.getJointInfo(body, link, physicsClientId=client)
            joint_type = JOINT_TYPES.get(info[2])
            if joint_type is not None:
                lower, upper = float(info[8]), float(info[9])
                limited = upper > lower
                out += (f"<joint name=\"{body_name(body, link)}j\" type=\"{joint_type}\" "
                        f'axis="{_numbers(info[13])}" limited="{"true" if limited else "false"}"'
                        + (f' range="{lower:.6g} {upper:.6g}"' if limited else "")
                        + (' actuatorgravcomp="true"' if gravcomp else "") + "/>")
        elif free:
            out += "<freejoint/>"
        if mass > 0:
            inertia = np.maximum(np.asarray(dynamics[2], dtype=float), 1e-6)
            out += (f'<inertial {_pose_attrs(_frame(dynamics[3], dynamics[4]))} mass="{mass:.6g}" '
                    f'diaginertia="{_numbers(inertia)}"/>')
        inertial_frame = _frame(dynamics[3], dynamics[4])
        shapes = []
        for data in collision.get(link, []):
            if data[2] == p.GEOM_MESH and data[4] in (b"", b"unknown_file"):
                # PyBullet loads a URDF's collision cylinder as a convex mesh of its own, with no file: the
                # cylinder it was read from is the link's visual one (the scenes' bars, a rose)
                shapes += [(d[2], d[3], d[4], d[5], d[6]) for d in visual.get(link, []) if d[2] == p.GEOM_CYLINDER]
            else:  # PyBullet gives a collision shape's frame from the link's inertial frame
                where = inertial_frame @ _frame(data[5], data[6])
                shapes.append((data[2], data[3], data[4], where[:3, 3], Rotation.from_matrix(where[:3, :3]).as_quat()))
        for index, (kind, dims, filename, position, quaternion) in enumerate(shapes):
            shape = writer.shape(kind, dims, filename.decode(errors="replace"))
            if shape is None:
                continue
            where = _frame(position, quaternion)
            out += (f"<geom name=\"{body_name(body, link)}g{index}\" {shape} {_pose_attrs(where)} "
                    f'group="{COLLISION}" contype="{group}" conaffinity="{affinity(group)}" '
                    f'friction="{friction:.6g} 0.005 0.0001" priority="{priority}" rgba="0 0 0 0"/>')
        for index, data in enumerate(visual.get(link, [])):
            shape = writer.shape(data[2], data[3], data[4].decode(errors="replace"))
            if shape is None:
                continue
            out += (f"<geom name=\"{body_name(body, link)}v{index}\" {shape} {_pose_attrs(_frame(data[5], data[6]))} "
                    f'group="{VISUAL}" contype="0" conaffinity="0" mass="0" rgba="{_numbers(data[7])}"/>')
        out += inside.get(link, "")
        for child in children.get(link, []):
            out += link_xml(child, frame)
        return out + "</body>"

    return link_xml(-1, np.eye(4))


def affinity(group: int) -> int:
    """The collision bits a group's geoms touch (see ``ROBOT_GROUP``)."""
    if group == ROBOT_GROUP:
        return WORLD_GROUP
    if group == WORLD_GROUP:
        return ROBOT_GROUP | FLOOR_GROUP
    return WORLD_GROUP


def mjcf_model(client: int, robot: int, scene_bodies: list[int], timestep: float, robot_inside: dict[int, str],
               extra_model: str = "", robot_gravcomp: bool = False) -> str:
    """The MJCF text of the robot (``robot``, its joints at 0, its root fixed where it stands) and the scene's
    bodies on ``client``, on a floor, with ``robot_inside``'s text inside the robot's links it names (a camera, a
    site) and ``extra_model`` added to the model (actuators, sensors); ``robot_gravcomp``: the robot's controller
    carries its weight. A scene's geoms take precedence in a contact's friction, so that a finger (friction 1) on
    a handle has the handle's friction, as PyBullet's product of the two gives it."""
    writer = _Writer(client)
    bodies = mirror_body(writer, robot, ROBOT_GROUP, inside=robot_inside, gravcomp=robot_gravcomp)
    for body in scene_bodies:
        free = float(p.getDynamicsInfo(body, -1, physicsClientId=client)[0]) > 0
        bodies += mirror_body(writer, body, WORLD_GROUP, free=free, priority=1)
    return ('<mujoco model="handlebt"><compiler angle="radian" autolimits="true" inertiafromgeom="false" '
            'boundmass="1e-4" boundinertia="1e-7"/>'
            f'<option timestep="{timestep:.8g}" integrator="implicitfast" cone="elliptic" impratio="10"/>'
            f'<default><geom solref="{_numbers(CONTACT_SOLREF)}" solimp="{_numbers(CONTACT_SOLIMP)}"/></default>'
            '<statistic extent="1" center="0 0 1"/>'
            '<visual><map znear="0.05" zfar="6"/><quality shadowsize="0"/>'
            '<headlight ambient="0.35 0.35 0.35" diffuse="0.55 0.55 0.55" specular="0 0 0"/></visual>'
            '<asset><texture name="sky" type="skybox" builtin="flat" rgb1="1 1 1" rgb2="1 1 1" width="8" height="8"/>'
            '<texture name="checker" type="2d" builtin="checker" rgb1="0.94 0.94 0.94" rgb2="0.63 0.71 0.95" '
            'width="64" height="64"/><material name="floor" texture="checker" texrepeat="1 1" texuniform="true" '
            f'specular="0" shininess="0" reflectance="0"/>{writer.assets()}</asset>'
            f'<worldbody><geom name="floor" type="plane" size="0 0 1" group="{COLLISION}" rgba="0 0 0 0" '
            f'contype="{FLOOR_GROUP}" conaffinity="{WORLD_GROUP}"/>'
            '<geom name="floor_drawn" type="plane" size="50 50 1" material="floor" contype="0" conaffinity="0"/>'
            '<light directional="true" pos="0 0 4" dir="0.3 0.2 -1" diffuse="0.45 0.45 0.45" specular="0 0 0" '
            'castshadow="false"/>'
            f"{bodies}</worldbody>{extra_model}</mujoco>")


def quaternion_xyzw(wxyz) -> np.ndarray:
    """MuJoCo's quaternion (w, x, y, z) as PyBullet's and scipy's (x, y, z, w)."""
    return np.array([wxyz[1], wxyz[2], wxyz[3], wxyz[0]])


def angle_wrap(value: float) -> float:
    return (value + math.pi) % (2 * math.pi) - math.pi
