"""Scene builders: a drawer cabinet, a fridge, a multi-drawer cabinet, a knob cabinet and a lever door, each
generated as a URDF (the doors' hardware in ``handlebt.sim.doors``).

Use ``build_scene`` with a config from ``handlebt.sim.scene_config``. Every handle is its own link
(so segmentation gives the bar alone) whose frame is the *handle frame*: x points out of the panel
toward the robot, y runs along the bar, z completes a right-handed frame. Grasp positions are
expressed in that frame so they transfer wherever the robot stands.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from handlebt.models.task import ArticulationKind
from handlebt.sim import doors
from handlebt.sim.bullet import p
from handlebt.sim.mechanisms import Mechanism
from handlebt.sim.placement import ORIGIN, Pose2D, placed, turned
from handlebt.sim.scene_config import (
    CARCASS_DEPTH,
    CabinetScene,
    FridgeScene,
    KnobCabinetScene,
    LeverDoorScene,
    UrdfScene,
)
from handlebt.sim.urdf_cache import cached_urdf
from handlebt.sim.urdf_parts import PANEL, bar_link, box, inertial, materials, standoffs

DRAWER_FACE_HEIGHT = 0.16
LEVER_FRICTION = 0.02  # N·m: the lever's shaft turning in its rose
# handle frame axes in the parent (panel) frame
DRAWER_HANDLE_RPY = (0.0, 0.0, np.pi)  # x out (-x world), y along the bar (-y world), z up
DOOR_HANDLE_RPY = tuple(Rotation.from_matrix(np.array([[-1, 0, 0], [0, 0, 1], [0, 1, 0]])).as_euler("xyz"))


@dataclass
class Articulation:
    """One thing the robot can open: its joint, its handle link, and what kind it is."""

    name: str
    kind: ArticulationKind  # a drawer (prismatic, metres) or a door (revolute, radians)
    body: int
    joint: int
    handle_link: int
    handle_class: str  # "horizontal_bar", "vertical_bar", "knob" or "lever"
    limit: float
    handle_half: tuple[float, float, float]  # the handle's half extents in its link's frame (m)
    friction: float
    hinge_axis_world: np.ndarray | None = None  # for doors
    hinge_point_world: np.ndarray | None = None
    handle_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)  # the handle's centre in its link's frame
    latch: Latch | None = None  # a door held shut until its lever is pressed
    mechanism: Mechanism | None = None  # what resists its joint (friction, a gasket, springs)

    def needed_force(self, opening: float, handle: np.ndarray) -> float:
        """The least force (N) that starts this joint opening from ``opening``, applied at ``handle`` (world) along
        its motion: its static friction, a gasket's or catch's hold, and the springs drawing it shut, by their
        declaration (ground truth, for the referee: no pull can open it with less). A latch, which its lever
        frees, and the lever's own spring are not in it."""
        if self.mechanism is None:
            resisting = self.friction
        else:
            resisting = self.mechanism.hold(opening) + max(0.0, -self.mechanism.drive(opening, 0.0))
        if self.kind == ArticulationKind.DRAWER:
            return resisting
        assert self.hinge_point_world is not None
        return resisting / float(np.linalg.norm((np.asarray(handle) - self.hinge_point_world)[:2]))


@dataclass(frozen=True)
class Latch:
    """Ground truth of a latched door: the lever's joint, and how far down it must turn to free the door."""

    lever_joint: int
    release_angle: float  # rad


@dataclass
class Decoy:
    """A visual-only handle (no collision, nothing to open): a round knob or a lever."""

    body: int
    link: int
    handle_class: str  # "knob" or "lever"


@dataclass
class Scene:
    """What a scene put in the world: its main body, what opens, the decoys, and every other body."""

    body: int
    articulations: list[Articulation]
    preset: str
    decoys: list[Decoy]
    fixtures: tuple[int, ...] = ()  # bodies of the scene besides ``body`` (a latch's keeper, a room's walls)
    mechanisms: tuple[Mechanism, ...] = ()  # every joint's resistance, applied before each physics step
    drawn: tuple[tuple[str, int], ...] = ()  # the bodies a recording draws, by name (empty: ``body``, as preset)

    def drawn_bodies(self) -> tuple[tuple[str, int], ...]:
        return self.drawn or ((self.preset, self.body),)




DECOY_SLOTS = ((0.20, -0.22), (-0.20, -0.22), (0.20, -0.40), (-0.20, -0.40))  # (y, z below the top handle)


def _decoy_links(count: int, front: float, top_handle: float) -> tuple[str, str]:
    """Knobs and levers alternately, standing on the carcass front (visual only)."""
    links, joints = "", ""
    for i in range(count):
        y, dz = DECOY_SLOTS[i]
        z = max(0.15, top_handle + dz)
        if i % 2 == 0:
            name, geometry = f"knob{i}", '<sphere radius="0.022"/>'
            origin = '<origin xyz="-0.03 0 0"/>'
        else:
            name, geometry = f"lever{i}", '<box size="0.02 0.11 0.018"/>'
            origin = '<origin xyz="-0.03 0.04 0"/>'
        links += (f'<link name="{name}">{inertial(0.05)}<visual>{origin}<geometry>{geometry}</geometry>'
                  f'<material name="handle"/></visual></link>')
        joints += (f'<joint name="{name}_mount" type="fixed"><parent link="{{parent}}"/><child link="{name}"/>'
                   f'<origin xyz="{front:.4f} {y:.4f} {z:.4f}"/></joint>')
    return links, joints


def _drawer_urdf(cfg, heights: list[float]) -> str:
    width, depth = 0.60, CARCASS_DEPTH[cfg.preset]
    top = max(heights) + DRAWER_FACE_HEIGHT / 2 + 0.04
    front = cfg.distance + PANEL  # cabinet carcass front; drawer faces stand PANEL proud of it
    links = [f'<link name="cabinet">{inertial(0)}'
             f'{box((front + depth / 2, 0, top / 2), (depth, width, top), "panel")}</link>']
    joints = []
    for i, z in enumerate(heights):
        face_w = width - 0.03
        drawer = (f'<link name="drawer{i}">{inertial(2.0)}'
                  f'{box((PANEL / 2, 0, 0), (PANEL, face_w, DRAWER_FACE_HEIGHT), "panel")}'
                  f'{box((PANEL + 0.21, 0, -0.02), (0.40, face_w - 0.04, 0.10), "dark", collide=False)}'
                  f"{standoffs(0.0, 0.0, 0.0, cfg.bar_length, cfg.standoff, 'y')}</link>")
        links.append(drawer)
        links.append(bar_link(f"handle{i}", cfg.bar_length, cfg.bar_radius))
        joints.append(f'<joint name="drawer{i}_slide" type="prismatic"><parent link="cabinet"/>'
                      f'<child link="drawer{i}"/><origin xyz="{cfg.distance:.4f} 0 {z:.4f}"/>'
                      f'<axis xyz="-1 0 0"/><limit lower="0" upper="{cfg.travel:.4f}" effort="1000" velocity="2"/>'
                      "</joint>")
        bar_x = -(cfg.standoff + cfg.bar_radius)
        joints.append(f'<joint name="handle{i}_mount" type="fixed"><parent link="drawer{i}"/>'
                      f'<child link="handle{i}"/><origin xyz="{bar_x:.4f} 0 0" '
                      f'rpy="{DRAWER_HANDLE_RPY[0]:.6f} {DRAWER_HANDLE_RPY[1]:.6f} {DRAWER_HANDLE_RPY[2]:.6f}"/>'
                      "</joint>")
    decoy_links, decoy_joints = _decoy_links(cfg.decoys, front, max(heights))
    return (f'<?xml version="1.0"?><robot name="{cfg.preset}">{materials(cfg)}'
            + "".join(links) + decoy_links + "".join(joints) + decoy_joints.replace("{parent}", "cabinet")
            + "</robot>")


def _fridge_urdf(cfg: FridgeScene) -> str:
    width, depth, height = cfg.door_width + 0.02, CARCASS_DEPTH[cfg.preset], 1.70
    front = cfg.distance + PANEL
    side = 1.0 if cfg.hinge_side == "left" else -1.0  # the robot faces +x: its left is +y
    hinge_y = side * (width / 2 - 0.01)
    door_h = height - 0.1
    handle_y = -side * (cfg.door_width - cfg.handle_inset)
    door = (f'<link name="door">{inertial(cfg.door_mass)}'
            f'{box((PANEL / 2, -side * cfg.door_width / 2, 0), (PANEL, cfg.door_width, door_h), "panel")}'
            + standoffs(0.0, handle_y, cfg.handle_height - door_h / 2 - 0.05, cfg.bar_length, cfg.standoff, "z") +
            "</link>")
    bar_x = -(cfg.standoff + cfg.bar_radius)
    handle_z = cfg.handle_height - (door_h / 2 + 0.05)
    rpy = DOOR_HANDLE_RPY
    return (f'<?xml version="1.0"?><robot name="fridge">{materials(cfg)}'
            f'<link name="body">{inertial(0)}'
            f'{box((front + depth / 2, 0, height / 2), (depth, width, height), "panel")}</link>'
            f"{door}{bar_link('handle0', cfg.bar_length, cfg.bar_radius)}"
            f'<joint name="door_hinge" type="revolute"><parent link="body"/><child link="door"/>'
            f'<origin xyz="{cfg.distance:.4f} {hinge_y:.4f} {door_h / 2 + 0.05:.4f}"/><axis xyz="0 0 {-side:g}"/>'
            f'<limit lower="0" upper="2.0" effort="1000" velocity="2"/></joint>'
            f'<joint name="handle0_mount" type="fixed"><parent link="door"/><child link="handle0"/>'
            f'<origin xyz="{bar_x:.4f} {handle_y:.4f} {handle_z:.4f}" '
            f'rpy="{rpy[0]:.6f} {rpy[1]:.6f} {rpy[2]:.6f}"/></joint></robot>')


JOINT_NAME, CHILD_LINK_NAME = 1, 12  # where getJointInfo gives a joint's name and its child link's


def _joint_named(body: int, name: str, client: int, field: int = JOINT_NAME) -> int:
    """The index of the joint named ``name`` (``field=CHILD_LINK_NAME``: of the link named so, a link's index
    being its parent joint's)."""
    for j in range(p.getNumJoints(body, physicsClientId=client)):
        if p.getJointInfo(body, j, physicsClientId=client)[field].decode() == name:
            return j
    raise KeyError(name)


GASKET_TRAVEL = 0.004  # m at the handle over which a fridge's magnetic gasket holds the shut door
CATCH_TRAVEL = 0.003  # m at the knob over which a cabinet's magnetic catch holds


def _door_mechanism(cfg, body: int, hinge: int) -> Mechanism:
    """What resists a door's hinge: friction, damping, and its preset's gasket, catch or closer."""
    if isinstance(cfg, FridgeScene):
        reach = cfg.door_width - cfg.handle_inset  # m from the hinge to the handle: a force there is a torque
        return Mechanism(body, hinge, cfg.joint_friction, breakaway=cfg.gasket_force * reach,
                         catch=GASKET_TRAVEL / reach, closing=cfg.closing_torque,
                         closing_range=float(np.radians(cfg.closing_angle)), damping=cfg.door_damping)
    if isinstance(cfg, KnobCabinetScene):
        reach = cfg.door_width - cfg.knob_inset
        return Mechanism(body, hinge, cfg.joint_friction, breakaway=cfg.catch_force * reach, catch=CATCH_TRAVEL / reach,
                         spring=cfg.closer_torque, damping=cfg.door_damping)
    return Mechanism(body, hinge, cfg.joint_friction, spring=cfg.closer_torque, damping=cfg.door_damping)


def _door(cfg, body: int, handle_class: str, handle_half, client: int, pose: Pose2D,
          handle_joint: str = "handle0_mount", handle_offset=(0.0, 0.0, 0.0)) -> Articulation:
    hinge = _joint_named(body, "door_hinge", client)
    handle = _joint_named(body, handle_joint, client)
    info = p.getJointInfo(body, hinge, physicsClientId=client)
    hinge_point = placed(pose, info[14])  # in the parent's frame: the fixture's (its fixed base at ``pose``)
    axis = turned(pose, info[13])
    mechanism = _door_mechanism(cfg, body, hinge)
    mechanism.start(client)
    return Articulation("door", ArticulationKind.DOOR, body, hinge, handle, handle_class, 2.0, tuple(handle_half),
                        cfg.handle_friction, axis, hinge_point, tuple(handle_offset), mechanism=mechanism)


def _load(urdf: str, preset: str, client: int, pose: Pose2D) -> int:
    orientation = p.getQuaternionFromEuler((0.0, 0.0, pose[2]))
    return p.loadURDF(cached_urdf(urdf, preset), (pose[0], pose[1], 0.0), orientation, useFixedBase=True,
                      physicsClientId=client)


def _drawers(cfg, client: int, pose: Pose2D) -> tuple[int, list[Articulation]]:
    if isinstance(cfg, CabinetScene):
        n = cfg.drawers
        heights = sorted((cfg.handle_height + (i - (n - 1) / 2) * cfg.drawer_spacing for i in range(n)), reverse=True)
    else:
        heights = [cfg.handle_height]
    body = _load(_drawer_urdf(cfg, heights), cfg.preset, client, pose)
    arts = []
    for i in range(len(heights)):
        joint = _joint_named(body, f"drawer{i}_slide", client)
        handle = _joint_named(body, f"handle{i}_mount", client)
        mechanism = Mechanism(body, joint, cfg.joint_friction, closing=cfg.soft_close,
                              closing_range=cfg.soft_close_range)
        mechanism.start(client)
        name = f"drawer{i}" if len(heights) > 1 else "drawer"
        arts.append(Articulation(name, ArticulationKind.DRAWER, body, joint, handle, "horizontal_bar", cfg.travel,
                                 (cfg.bar_radius, cfg.bar_length / 2, cfg.bar_radius), cfg.handle_friction,
                                 mechanism=mechanism))
    return body, arts


def _urdf_fixture(cfg: UrdfScene, client: int, pose: Pose2D) -> tuple[int, Articulation]:
    """A user's own furniture: its file loaded with its root frame at ``distance`` ahead of ``pose``, its named
    joint and handle link found (the file was checked before the run)."""
    position = placed(pose, (cfg.distance, 0.0, 0.0))
    body = p.loadURDF(str(Path(cfg.file).resolve()), position.tolist(), p.getQuaternionFromEuler((0.0, 0.0, pose[2])),
                      useFixedBase=True, physicsClientId=client)
    joint, link = _joint_named(body, cfg.joint, client), _joint_named(body, cfg.handle_link, client, CHILD_LINK_NAME)
    info = p.getJointInfo(body, joint, physicsClientId=client)
    door = info[2] == p.JOINT_REVOLUTE
    # the handle's extent (PyBullet's bounding box, its contact margin of a few millimetres on), into its own frame
    lower, upper = p.getAABB(body, link, physicsClientId=client)
    state = p.getLinkState(body, link, computeForwardKinematics=True, physicsClientId=client)
    rotation = Rotation.from_quat(state[5]).as_matrix()
    corners = np.array([[x, y, z] for x in (lower[0], upper[0]) for y in (lower[1], upper[1])
                        for z in (lower[2], upper[2])])
    local = (corners - np.array(state[4])) @ rotation
    low, high = local.min(axis=0), local.max(axis=0)
    mechanism = Mechanism(body, joint, cfg.joint_friction)
    mechanism.start(client)
    hinge_point = axis = None
    if door:  # the joint's frame is its child link's: where the hinge is, and its axis, in the world
        moved = p.getLinkState(body, joint, computeForwardKinematics=True, physicsClientId=client)
        hinge_point = np.array(moved[4])
        axis = Rotation.from_quat(moved[5]).apply(np.array(info[13]))
    art = Articulation(cfg.joint, ArticulationKind.DOOR if door else ArticulationKind.DRAWER, body, joint, link,
                       cfg.handle_class, float(info[9]), tuple((high - low) / 2), cfg.handle_friction, axis,
                       hinge_point, tuple((high + low) / 2), mechanism=mechanism)
    return body, art


def build_scene(cfg, client: int, pose: Pose2D = ORIGIN) -> Scene:
    """Load one fixture's bodies into ``client``, its own frame at ``pose``, and return its articulations."""
    fixtures: tuple[int, ...] = ()
    extra: tuple[Mechanism, ...] = ()  # mechanisms of joints that open nothing themselves (a lever's)
    if isinstance(cfg, FridgeScene):
        body = _load(_fridge_urdf(cfg), cfg.preset, client, pose)
        arts = [_door(cfg, body, "vertical_bar", (cfg.bar_radius, cfg.bar_length / 2, cfg.bar_radius), client, pose)]
    elif isinstance(cfg, KnobCabinetScene):
        body = _load(doors.knob_cabinet_urdf(cfg), cfg.preset, client, pose)
        arts = [_door(cfg, body, "knob", (cfg.knob_radius,) * 3, client, pose)]
    elif isinstance(cfg, UrdfScene):
        body, art = _urdf_fixture(cfg, client, pose)
        arts = [art]
    elif isinstance(cfg, LeverDoorScene):
        body = _load(doors.lever_door_urdf(cfg), cfg.preset, client, pose)
        half = (doors.LEVER_DEPTH / 2, cfg.lever_length / 2, doors.LEVER_THICKNESS / 2)
        art = _door(cfg, body, "lever", half, client, pose, "lever_shaft", doors.grip_centre(cfg))
        art.latch = Latch(art.handle_link, float(np.radians(cfg.latch_angle)))
        lever = Mechanism(body, art.handle_link, LEVER_FRICTION, spring=cfg.spring_torque, stiffness=cfg.spring_rate)
        lever.start(client)
        extra = (lever,)
        fixtures = (doors.add_keeper(cfg, client, pose),)
        arts = [art]
    else:
        body, arts = _drawers(cfg, client, pose)
    for art in arts:
        p.changeDynamics(body, art.handle_link, lateralFriction=art.friction, physicsClientId=client)
    decoys = []
    for j in range(p.getNumJoints(body, physicsClientId=client) if not isinstance(cfg, UrdfScene) else 0):
        link_name = p.getJointInfo(body, j, physicsClientId=client)[12].decode()
        if link_name.startswith(("knob", "lever")):
            decoys.append(Decoy(body, j, "knob" if link_name.startswith("knob") else "lever"))
    mechanisms = tuple(art.mechanism for art in arts if art.mechanism is not None) + extra
    return Scene(body, arts, cfg.preset, decoys, fixtures, tuple(m for m in mechanisms if not m.passive))
