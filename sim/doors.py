"""Doors with working hardware: a cabinet door with a round knob, and a latched door with a lever.

Use ``knob_cabinet_urdf`` and ``lever_door_urdf`` through ``handlebt.sim.scenes.build_scene``. The
lever door's latch is physics: the lever and a bolt are one rigid part on the lever's shaft, the bolt
reaches past the door's free edge into the frame, where a keeper (a fixed box, its own body, so that it
collides with the bolt) stands in its way, and the door swings only once the lever has turned the bolt
up past the keeper's top. A preloaded return spring, stiffer the farther the lever turns
(``handlebt.sim.mechanisms``), holds the lever up. Nothing unlocks a joint from a script. A door that is
pulled open is a cupboard's (the bolt and keeper inside the body, behind the door); one that is pushed
hangs on the face of a wall's doorway, the room empty beyond it (the bolt in the door's thickness, the
keeper on the frame beside the door's edge, behind the bolt).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from handlebt.sim.bullet import p
from handlebt.sim.placement import Pose2D, placed
from handlebt.sim.scene_config import CARCASS_DEPTH, KnobCabinetScene, LeverDoorScene
from handlebt.sim.urdf_parts import PANEL, box, inertial, materials

KNOB_DOOR_BOTTOM, KNOB_CABINET_TOP = 0.45, 1.05  # m: the wall cabinet's door spans these heights
STEM_RADIUS = 0.006  # m

LEVER_DOOR_BOTTOM, LEVER_DOOR_TOP = 0.05, 1.95  # m: the tall door spans these heights
FRAME_MARGIN = 0.04  # m of frame beside each edge of the lever door
LEVER_STANDOFF = 0.035  # m from the door's face to the lever's centre line
LEVER_DEPTH, LEVER_THICKNESS = 0.018, 0.016  # m: the grip's cross-section (out of the door, up)
GRIP_BEHIND = 0.012  # m the grip starts behind the pivot (the shaft's rose)
SHAFT_RADIUS = 0.009  # m
ROSE_RADIUS, ROSE_THICKNESS = 0.027, 0.008  # m: the round plate on the door around the lever's shaft
BOLT_THROW = 0.012  # m the bolt reaches past the door's free edge
BOLT_THICKNESS, BOLT_DEPTH = 0.008, 0.010  # m
BOLT_BEHIND = 0.02  # m behind a pulled door's back face: the bolt's centre (inside the cupboard)
DOORWAY_GAP = 0.003  # m between a pushed door's edges and its doorway
WALL_DEPTH, JAMB_WIDTH = 0.12, 0.4  # m
KEEPER_CLEARANCE = 0.001  # m between the closed door's bolt and edge and the keeper
BOLT_RIDE = 0.0035  # m a pulled bolt rides up the keeper's edge before it slips over (measured: without it the
# door opened about 3-4 degrees before the declared angle under a 30 N pull)


def knob_cabinet_urdf(cfg: KnobCabinetScene) -> str:
    """A body with a hinged door; the knob (a sphere on its stem: one part, the handle link) near the free edge."""
    width, depth, height = cfg.door_width + 0.02, CARCASS_DEPTH[cfg.preset], KNOB_CABINET_TOP
    side = 1.0 if cfg.hinge_side == "left" else -1.0  # the robot faces +x: its left is +y
    hinge_y = side * (width / 2 - 0.01)
    door_h = KNOB_CABINET_TOP - KNOB_DOOR_BOTTOM
    centre_z = KNOB_DOOR_BOTTOM + door_h / 2
    knob_y = -side * (cfg.door_width - cfg.knob_inset)
    knob_z = cfg.knob_height - centre_z
    door = (f'<link name="door">{inertial(cfg.door_mass)}'
            f'{box((PANEL / 2, -side * cfg.door_width / 2, 0), (PANEL, cfg.door_width, door_h), "panel")}'
            "</link>")
    sphere = f'<geometry><sphere radius="{cfg.knob_radius:.4f}"/></geometry>'
    stem_origin = f'<origin xyz="{cfg.knob_radius + cfg.stem / 2:.4f} 0 0" rpy="0 {np.pi / 2:.6f} 0"/>'
    stem = f'<geometry><cylinder radius="{STEM_RADIUS}" length="{cfg.stem:.4f}"/></geometry>'
    knob = (f'<link name="handle0">{inertial(0.05)}<visual>{sphere}<material name="handle"/></visual>'
            f"<collision>{sphere}</collision><visual>{stem_origin}{stem}<material name=\"handle\"/></visual>"
            f"<collision>{stem_origin}{stem}</collision></link>")
    front = cfg.distance + PANEL
    return (f'<?xml version="1.0"?><robot name="knob_cabinet">{materials(cfg)}'
            f'<link name="body">{inertial(0)}'
            f'{box((front + depth / 2, 0, height / 2), (depth, width, height), "panel")}</link>'
            f"{door}{knob}"
            f'<joint name="door_hinge" type="revolute"><parent link="body"/><child link="door"/>'
            f'<origin xyz="{cfg.distance:.4f} {hinge_y:.4f} {centre_z:.4f}"/><axis xyz="0 0 {-side:g}"/>'
            f'<limit lower="0" upper="2.0" effort="1000" velocity="2"/></joint>'
            f'<joint name="handle0_mount" type="fixed"><parent link="door"/><child link="handle0"/>'
            f'<origin xyz="{-(cfg.stem + cfg.knob_radius):.4f} {knob_y:.4f} {knob_z:.4f}"/></joint></robot>')


@dataclass(frozen=True)
class LeverGeometry:
    """Where the lever door's parts are, in the closed door's frame (origin on the hinge, axes as the world's)."""

    side: float  # +1: hinged on the robot's left
    push: bool  # the door swings away from the robot
    hinge: tuple[float, float, float]  # the door frame's origin in the world (on the hinge)
    front: float  # the door's front face, along the door frame's x
    pivot: tuple[float, float, float]
    bolt_x: float  # the bolt's centre along the door frame's x
    keeper_centre: tuple[float, float, float]
    keeper_size: tuple[float, float, float]
    press_limit: float  # rad the lever turns down at most

    @property
    def hinge_axis(self) -> float:
        """The hinge axis's z in the world (positive turns open the door)."""
        return self.side if self.push else -self.side

    @classmethod
    def of(cls, cfg: LeverDoorScene) -> LeverGeometry:
        side, push = (1.0 if cfg.hinge_side == "left" else -1.0), cfg.swing == "push"
        centre_z = (LEVER_DOOR_BOTTOM + LEVER_DOOR_TOP) / 2
        front = -PANEL if push else 0.0  # a pushed door turns about its back face's edge, a pulled one its front's
        pivot = (front - LEVER_STANDOFF, -side * (cfg.door_width - cfg.lever_inset), cfg.lever_height - centre_z)
        latch = np.radians(cfg.latch_angle)
        reach = cfg.lever_inset + KEEPER_CLEARANCE  # from the pivot to where the bolt crosses into the keeper
        half_height = reach * np.sin(latch) - BOLT_THICKNESS / 2 * np.cos(latch) + BOLT_RIDE
        if push:  # the bolt in the door's thickness, the keeper behind it (the way the door would go)
            bolt_x = front + PANEL / 2
            near_x, far_x = bolt_x + BOLT_DEPTH / 2 + KEEPER_CLEARANCE, bolt_x + BOLT_DEPTH / 2 + 0.014
        else:  # the bolt inside the cupboard, the keeper between it and the door's back
            bolt_x = PANEL + BOLT_BEHIND
            near_x, far_x = PANEL + KEEPER_CLEARANCE, bolt_x - BOLT_DEPTH / 2 - KEEPER_CLEARANCE
        near, far = cfg.door_width + KEEPER_CLEARANCE, cfg.door_width + BOLT_THROW + 0.01
        keeper_centre = ((near_x + far_x) / 2, -side * (near + far) / 2, pivot[2])
        keeper_size = (far_x - near_x, far - near, 2 * half_height)
        hinge_x = cfg.distance + (PANEL if push else 0.0)
        return cls(side, push, (hinge_x, side * cfg.door_width / 2, centre_z), front, pivot, bolt_x, keeper_centre,
                   keeper_size, min(np.radians(75.0), latch + np.radians(30.0)))


def grip_centre(cfg: LeverDoorScene) -> tuple[float, float, float]:
    """The grip's centre in the lever's frame (its origin on the pivot; the grip runs toward the hinge)."""
    side = 1.0 if cfg.hinge_side == "left" else -1.0
    return 0.0, side * (cfg.lever_length / 2 - GRIP_BEHIND), 0.0


def _frame(cfg: LeverDoorScene, g: LeverGeometry) -> str:
    """What the door is hung in: a cupboard's body behind it (pulled), or a wall with a doorway (pushed)."""
    if not g.push:
        width, depth, height = cfg.door_width + 2 * FRAME_MARGIN, CARCASS_DEPTH[cfg.preset], LEVER_DOOR_TOP + 0.05
        front = cfg.distance + PANEL
        return box((front + depth / 2, 0, height / 2), (depth, width, height), "panel")
    x = cfg.distance + PANEL + WALL_DEPTH / 2  # the wall's face behind the door's: the door hangs on its face
    opening = cfg.door_width / 2 + DOORWAY_GAP
    height = LEVER_DOOR_TOP + 0.3
    jambs = "".join(box((x, sign * (opening + JAMB_WIDTH / 2), height / 2), (WALL_DEPTH, JAMB_WIDTH, height), "panel")
                    for sign in (-1, 1))
    lintel_z = LEVER_DOOR_TOP + DOORWAY_GAP
    return jambs + box((x, 0, (lintel_z + height) / 2), (WALL_DEPTH, 2 * opening, height - lintel_z), "panel")


def lever_door_urdf(cfg: LeverDoorScene) -> str:
    """The door's frame, its door on a hinge, the lever (grip, shaft and bolt: one link) on its own joint."""
    g = LeverGeometry.of(cfg)
    side = g.side
    door_h = LEVER_DOOR_TOP - LEVER_DOOR_BOTTOM
    rose = (f'<origin xyz="{g.front - ROSE_THICKNESS / 2:.4f} {g.pivot[1]:.4f} {g.pivot[2]:.4f}" '
            f'rpy="0 {np.pi / 2:.6f} 0"/><geometry><cylinder radius="{ROSE_RADIUS}" length="{ROSE_THICKNESS}"/>'
            "</geometry>")
    door = (f'<link name="door">{inertial(cfg.door_mass)}'
            f'{box((g.front + PANEL / 2, -side * cfg.door_width / 2, 0), (PANEL, cfg.door_width, door_h), "panel")}'
            f'<visual>{rose}<material name="handle"/></visual><collision>{rose}</collision></link>')
    grip_y = grip_centre(cfg)[1]
    shaft = (f'<origin xyz="{LEVER_STANDOFF / 2:.4f} 0 0" rpy="0 {np.pi / 2:.6f} 0"/>'
             f'<geometry><cylinder radius="{SHAFT_RADIUS}" length="{LEVER_STANDOFF:.4f}"/></geometry>')
    bolt_length = cfg.lever_inset + BOLT_THROW
    bolt = (f'<collision><origin xyz="{g.bolt_x - g.pivot[0]:.4f} {-side * bolt_length / 2:.4f} 0"/>'
            f'<geometry><box size="{BOLT_DEPTH} {bolt_length:.4f} {BOLT_THICKNESS}"/></geometry></collision>')
    lever = (f'<link name="handle0"><inertial><mass value="0.3"/>'
             '<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>'
             f'{box((0.0, grip_y, 0.0), (LEVER_DEPTH, cfg.lever_length, LEVER_THICKNESS), "handle")}'
             f'<visual>{shaft}<material name="handle"/></visual><collision>{shaft}</collision>{bolt}</link>')
    hx, hy, hz = g.hinge
    px, py, pz = g.pivot
    return (f'<?xml version="1.0"?><robot name="lever_door">{materials(cfg)}'
            f'<link name="body">{inertial(0)}{_frame(cfg, g)}</link>'
            f"{door}{lever}"
            f'<joint name="door_hinge" type="revolute"><parent link="body"/><child link="door"/>'
            f'<origin xyz="{hx:.4f} {hy:.4f} {hz:.4f}"/><axis xyz="0 0 {g.hinge_axis:g}"/>'
            f'<limit lower="0" upper="2.0" effort="1000" velocity="2"/></joint>'
            f'<joint name="lever_shaft" type="revolute"><parent link="door"/><child link="handle0"/>'
            f'<origin xyz="{px:.4f} {py:.4f} {pz:.4f}"/><axis xyz="{-side:g} 0 0"/>'
            f'<limit lower="0" upper="{g.press_limit:.4f}" effort="100" velocity="5"/></joint></robot>')


def add_keeper(cfg: LeverDoorScene, client: int, pose: Pose2D) -> int:
    """The keeper the bolt hooks behind: a fixed box in the frame (collision only, hidden in the body), the door's
    own frame at ``pose``."""
    g = LeverGeometry.of(cfg)
    # PyBullet keeps this shape for the client's life (removeCollisionShape frees none: "TODO: dealloc"),
    # so a reused stage holds one small box more per lever-door world; measured, not mended
    shape = p.createCollisionShape(p.GEOM_BOX, halfExtents=[s / 2 for s in g.keeper_size], physicsClientId=client)
    centre = placed(pose, np.add(g.hinge, g.keeper_centre))
    orientation = p.getQuaternionFromEuler((0.0, 0.0, pose[2]))
    return p.createMultiBody(0, shape, -1, centre.tolist(), orientation, physicsClientId=client)
