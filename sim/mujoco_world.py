"""The same world in MuJoCo: the robot, the scene, the referee and the camera, on a second physics engine.

Use ``build_mujoco_world`` (``--engine mujoco``) where ``handlebt.sim.world.build_world`` would be used: it takes
the same ``scene:`` block and seed, builds the same scene from the same declarations, gives the skills the same
robot interface (``handlebt.behaviours.robot``), and the referee scores from MuJoCo's ground truth. Everything
that moves is MuJoCo's own: contacts (soft, with elliptic friction cones), the solver, the joints' motors
(the arm's and the base's position servos, velocity-limited as the robot's driver limits them; the fingers'
velocity servos, up to the commanded force), the mechanisms' friction and springs
(each joint's ``frictionloss`` and an applied force, from the same ``Mechanism``), and the camera's renderer
(OpenGL through EGL, headless). What is shared is what a real robot would share: the robot's own kinematic
model (its IK and the efforts it expects), the sensor model and the faults.

The scene's URDF is read by PyBullet's loader, on a stage that is never stepped, and written out as MuJoCo
bodies link by link (``handlebt.sim.mujoco_model``): both engines start from one reading of every file.
"""

from __future__ import annotations

import os
import sys
import warnings
from pathlib import Path
from typing import Any

if "mujoco" not in sys.modules:
    os.environ.setdefault("MUJOCO_GL", "egl")  # a headless OpenGL context: MuJoCo picks its backend on import

import mujoco
import numpy as np

from handlebt.models.geometry import OrientedBox
from handlebt.models.task import ArticulationKind
from handlebt.sim.bullet import p
from handlebt.sim.camera import FAR, NEAR, Frame, HeadCamera
from handlebt.sim.mechanisms import Mechanism
from handlebt.sim.mujoco_model import (
    CONTACT_SOLIMP,
    CONTACT_SOLREF,
    WORLD_GROUP,
    GeomOwner,
    affinity,
    body_name,
    mjcf_model,
    owner_of,
    quaternion_xyzw,
)
from handlebt.sim.placement import Pose2D
from handlebt.sim.robot import ARM_FORCES, FINGER_OPEN, MobileManipulator
from handlebt.sim.scene_config import MjcfScene, scene_from_dict
from handlebt.sim.scenes import Articulation, Scene
from handlebt.sim.sensors import REALISTIC, SensorModel
from handlebt.sim.stage import WRIST_SENSOR_JOINT
from handlebt.sim.world import FINGERS_STILL, SUBSTEPS, SimWorld, VisualShape

MUJOCO_SUBSTEPS = 8
"""MuJoCo steps per control step (1/480 s each): its position servos are explicit springs, stable at the gains
that hold the arm within a millimetre only at this step."""
BASE_SERVO = (2.0e5, 1.2e4, 5000.0)  # kp (N/m, N·m/rad), kv, force limit of each base joint
ARM_SERVO = ((6000.0, 120.0), (6000.0, 120.0), (6000.0, 120.0), (6000.0, 120.0), (1500.0, 25.0), (1500.0, 25.0),
             (1500.0, 25.0))  # kp (N·m/rad), kv (N·m·s/rad) of each arm joint; force limits: the Panda's
FINGER_SERVO = (20.0, 2000.0)
"""Each finger's velocity servo, as PyBullet's (and a gripper's) motor is: its speed set to ``gain`` (1/s) times
how far it is from its target, within the commanded speed, driven with ``kv`` (N·s/m) up to the commanded force.
A finger stopped on a handle short of its target so squeezes with the whole commanded force, where a position
servo would squeeze with its stiffness times the shortfall (half of it on a 12 mm bar, measured)."""
ARMATURE = 0.1  # kg·m²: each arm joint's reflected rotor inertia (the Panda's are ~0.1-0.3)
FINGER_LINKS = ("panda_leftfinger", "panda_rightfinger")


def _warned(message: str) -> None:
    """MuJoCo's warnings, to stderr, less those of no consequence (the Panda's meshes lack texture coordinates,
    which nothing uses); by default MuJoCo also writes each to MUJOCO_LOG.TXT in whatever folder the run is in."""
    if "texture coordinate" not in message:
        print(f"MuJoCo: {message}", file=sys.stderr)


if mujoco.get_mju_user_warning() is None:  # the program's own handler, where it has one, stays
    mujoco.set_mju_user_warning(_warned)

UNDECLARED_FRICTION = 1.0  # N or N·m: what holds a moving joint no mechanism declares (PyBullet's idle motor)


MJCF_BODY = 1 << 20
"""The body number an MJCF fixture's parts go by (its root -1, then its bodies in order), where PyBullet's bodies
go by theirs: the referee, the segmentation and the recorder name every part by (body, link)."""
MJCF_PREFIX = "fixture/"


class MujocoEngine:
    """One MuJoCo model and its data, and the maps from the robot's and the scene's (body, link) to its bodies,
    joints and geoms."""

    def __init__(self, model: Any):
        self.model = model
        self.data = mujoco.MjData(model)
        self.bodies: dict[tuple[int, int], int] = {}
        self.joints: dict[tuple[int, int], int] = {}
        for b in range(model.nbody):
            owner = owner_of(model.body(b).name + "g")
            if owner is not None:
                self.bodies[(owner.body, owner.link)] = b
        for j in range(model.njnt):
            name = model.joint(j).name
            owner = owner_of(name[:-1] + "g") if name.endswith("j") else None
            if owner is not None:
                self.joints[(owner.body, owner.link)] = j
        self.owners: list[GeomOwner | None] = [owner_of(model.geom(g).name) for g in range(model.ngeom)]
        attached = [b for b in range(model.nbody) if model.body(b).name.startswith(MJCF_PREFIX)]
        self.attached = {b: index - 1 for index, b in enumerate(attached)}  # an MJCF fixture's bodies: their links
        for b, link in self.attached.items():
            self.bodies[(MJCF_BODY, link)] = b
        for j in range(model.njnt):
            if int(model.jnt_bodyid[j]) in self.attached:
                self.joints[(MJCF_BODY, self.attached[int(model.jnt_bodyid[j])])] = j
        for g in range(model.ngeom):
            part = self.attached.get(int(model.geom_bodyid[g]))
            if part is not None:
                self.owners[g] = GeomOwner(MJCF_BODY, part, not (model.geom_contype[g] or model.geom_conaffinity[g]))
        self.segments = np.full(model.ngeom + 1, -1, dtype=np.int64)
        """Each geom's segmentation label, as PyBullet's (body + ((link + 1) << 24); -1: none, the last: no geom)."""
        for g, owner in enumerate(self.owners):
            if owner is not None:
                self.segments[g] = owner.body + ((owner.link + 1) << 24)
        self.renderer: Any = None

    def body(self, body: int, link: int) -> int:
        return self.bodies[(body, link)]

    def joint(self, body: int, link: int) -> int:
        """MuJoCo's joint of the PyBullet joint ``link`` of ``body`` (-1 where that joint is fixed)."""
        return self.joints.get((body, link), -1)

    def address(self, body: int, link: int) -> tuple[int, int]:
        """Where MuJoCo keeps the position and the velocity of the PyBullet joint ``link`` of ``body``."""
        joint = self.joint(body, link)
        return int(self.model.jnt_qposadr[joint]), int(self.model.jnt_dofadr[joint])

    def close(self) -> None:
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None


def _with_fixture(xml: str, cfg: MjcfScene) -> Any:
    """The compiled model of ``xml`` with an MJCF fixture's bodies in it, its world frame ``distance`` ahead of the
    origin: its geoms touch the robot, not each other (as a shipped fixture's parts), and the handle's friction
    is the scene's and takes precedence, as every scene surface's does."""
    spec = mujoco.MjSpec.from_string(xml)
    fixture = mujoco.MjSpec.from_file(str(Path(cfg.file).resolve()))
    spec.attach(fixture, frame=spec.worldbody.add_frame(pos=[cfg.distance, 0.0, 0.0]), prefix=MJCF_PREFIX)
    handle = MJCF_PREFIX + cfg.handle_body
    for geom in spec.geoms:
        if not geom.parent.name.startswith(MJCF_PREFIX):
            continue
        if geom.contype or geom.conaffinity:
            geom.contype, geom.conaffinity = WORLD_GROUP, affinity(WORLD_GROUP)
            geom.priority = 1
            if geom.parent.name == handle:
                geom.friction = [cfg.handle_friction, geom.friction[1], geom.friction[2]]
        geom.solref, geom.solimp = list(CONTACT_SOLREF), list(CONTACT_SOLIMP)
    with warnings.catch_warnings():  # the Panda's meshes lack texture coordinates, which nothing uses
        warnings.filterwarnings("ignore", message=".*texture coordinate")
        return spec.compile()


class MujocoManipulator(MobileManipulator):
    """The mobile manipulator in MuJoCo: its joints read and driven there, its indices and its kinematic model
    (IK, holding efforts) those of the robot's URDF, as PyBullet numbers it."""

    def __init__(self, client: int, body: int, base_pose: tuple[float, float, float], engine: MujocoEngine):
        self.engine = engine
        model = engine.model
        self._qpos: dict[int, int] = {}
        self._dof: dict[int, int] = {}
        for j in range(p.getNumJoints(body, physicsClientId=client)):
            joint = engine.joint(body, j)
            if joint >= 0:
                self._qpos[j], self._dof[j] = int(model.jnt_qposadr[joint]), int(model.jnt_dofadr[joint])
        self._actuator = {j: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"servo{j}") for j in self._dof}
        self._reference: dict[int, float] = {}  # each servo's setpoint now, moving to its target at its speed
        self._target: dict[int, float] = {}
        self._speed: dict[int, float] = {}
        self._bodies: dict[int, int] = {}
        super().__init__(client, body, base_pose)
        self._bodies = {link: engine.body(body, link) for link in self.link_index.values()}

    def dof(self, joint: int) -> int:
        """MuJoCo's degree of freedom of the robot's joint ``joint``."""
        return self._dof[joint]

    def _servo(self, joints: list[int], targets, speed: float) -> None:
        for joint, target in zip(joints, targets, strict=True):
            self._target[joint], self._speed[joint] = float(target), float(speed)

    def before_substep(self, dt: float) -> None:
        """Move each position servo's setpoint toward its target, no faster than its commanded speed; set each
        finger's speed toward its target."""
        ctrl, qpos = self.engine.data.ctrl, self.engine.data.qpos
        gain = FINGER_SERVO[0]
        for joint in self.fingers:
            speed = self._speed[joint]
            toward = gain * (self._target[joint] - qpos[self._qpos[joint]])
            ctrl[self._actuator[joint]] = min(max(toward, -speed), speed)
        for joint, target in self._target.items():
            if joint in self.fingers:
                continue
            now = self._reference[joint]
            step = self._speed[joint] * dt
            now = min(max(target, now - step), now + step)
            self._reference[joint] = now
            ctrl[self._actuator[joint]] = now

    # -- state -------------------------------------------------------------------------------

    def reset(self, base_pose: tuple[float, float, float], arm: tuple[float, ...]) -> None:
        self.stepped = False
        data = self.engine.data
        values = {**dict(zip(self.base, base_pose, strict=True)), **dict(zip(self.arm, arm, strict=True)),
                  **{finger: FINGER_OPEN for finger in self.fingers}}
        for joint, value in values.items():
            data.qpos[self._qpos[joint]] = value
            data.qvel[self._dof[joint]] = 0.0
            self._reference[joint] = float(value)
        self.command_base(base_pose)
        self.command_arm(np.array(arm))
        self.command_gripper(FINGER_OPEN, 20.0)
        self.before_substep(0.0)
        mujoco.mj_forward(self.engine.model, data)

    def joint_feedback(self, joints: list[int]) -> list[tuple]:
        data = self.engine.data
        if not self.stepped:
            return [(float(data.qpos[self._qpos[j]]), float(data.qvel[self._dof[j]]), (0.0,) * 6, 0.0) for j in joints]
        # the joint's motor effort: its servo's force and the weight its controller carries (gravity compensation)
        return [(float(data.qpos[self._qpos[j]]), float(data.qvel[self._dof[j]]), (0.0,) * 6,
                 float(data.qfrc_actuator[self._dof[j]])) for j in joints]

    def joint_positions(self, joints: list[int]) -> np.ndarray:
        qpos = self.engine.data.qpos
        return np.array([qpos[self._qpos[j]] for j in joints])

    def link_pose(self, link: int) -> tuple[np.ndarray, np.ndarray]:
        data, body = self.engine.data, self._bodies[link]
        return data.xpos[body].copy(), quaternion_xyzw(data.xquat[body])

    def contacts_with(self, body: int, link: int | None = None) -> list[list[tuple]]:
        raise NotImplementedError("MujocoWorld reads contacts itself")

    # -- commands ----------------------------------------------------------------------------

    def command_arm(self, joints: np.ndarray, max_velocity: float = 1.5) -> None:
        self.arm_setpoint = np.array(joints, dtype=float)
        self._servo(self.arm, self.arm_setpoint, max_velocity)

    def command_base(self, pose: tuple[float, float, float] | np.ndarray, max_velocity: float = 0.5) -> None:
        self._servo(self.base, pose, max_velocity)

    def command_gripper(self, opening: float, force: float) -> None:
        self.grip_force = force
        target = float(np.clip(opening / 2 if opening < FINGER_OPEN else FINGER_OPEN, 0.0, FINGER_OPEN))
        model = self.engine.model
        for joint in self.fingers:
            model.actuator_forcerange[self._actuator[joint]] = (-force, force)
        self._servo(self.fingers, [target] * len(self.fingers), 0.1)


def _robot_parts(client: int, robot: int) -> tuple[dict[int, str], str]:
    """What the robot's model adds to its links (the head camera, the wrist's sensor site) and to the model (a
    position servo on each of its joints, the wrist's force-torque sensor)."""
    links = {p.getJointInfo(robot, j, physicsClientId=client)[12].decode(): j
             for j in range(p.getNumJoints(robot, physicsClientId=client))}
    joints = {p.getJointInfo(robot, j, physicsClientId=client)[1].decode(): j
              for j in range(p.getNumJoints(robot, physicsClientId=client))}
    camera = HeadCamera()
    inside = {links["head_camera"]: f'<camera name="head" fovy="{camera.fov}" xyaxes="0 -1 0 0 0 1"/>',
              joints[WRIST_SENSOR_JOINT]: '<site name="wrist"/>'}
    servos = []
    for name, (kp, kv, force) in zip(("base_x", "base_y", "base_yaw"), [BASE_SERVO] * 3, strict=True):
        servos.append((joints[name], kp, kv, force))
    for i, ((kp, kv), force) in enumerate(zip(ARM_SERVO, ARM_FORCES, strict=True)):
        servos.append((joints[f"panda_joint{i + 1}"], kp, kv, force))
    actuators = "".join(f'<position name="servo{j}" joint="{body_name(robot, j)}j" kp="{kp:g}" kv="{kv:g}" '
                        f'forcerange="{-force:g} {force:g}"/>' for j, kp, kv, force in servos)
    actuators += "".join(f'<velocity name="servo{joints[name]}" joint="{body_name(robot, joints[name])}j" '
                         f'kv="{FINGER_SERVO[1]:g}" forcerange="-20 20"/>'
                         for name in ("panda_finger_joint1", "panda_finger_joint2"))
    sensors = '<force name="wrist_force" site="wrist"/><torque name="wrist_torque" site="wrist"/>'
    return inside, f"<actuator>{actuators}</actuator><sensor>{sensors}</sensor>"


class MujocoWorld(SimWorld):
    """One MuJoCo world (headless), advanced one control step at a time; the same scenes, robot interface and
    referee as ``SimWorld``'s."""

    engine_name = "mujoco"
    draws_robot_as_modelled = False  # MuJoCo's port draws the hand alone (the arm's link meshes do not convert), the
    # hand's depth ~5 mm off the robot's model: the robot cannot calibrate its camera here, and keeps its error

    def __init__(self, config: Any, seed: int, gui: bool = False, sensors: SensorModel = REALISTIC):
        if gui:
            raise ValueError("the MuJoCo engine runs headless: --gui is PyBullet's")
        self.engine: MujocoEngine | None = None
        super().__init__(config, seed, gui=False, sensors=sensors)
        engine = self._engine()
        links = self.robot.link_index
        self._finger_links = tuple(links[name] for name in FINGER_LINKS)
        self._furniture = frozenset(self.furniture)
        self._handles = {(art.body, art.handle_link): art for art in self.articulations}
        declared = {id(m): m for m in (*(a.mechanism for a in self.articulations if a.mechanism is not None),
                                       *self.scene.mechanisms)}
        self._mechanisms = [(m, *engine.address(m.body, m.joint)) for m in declared.values()]
        held = {(m.body, m.joint) for m in declared.values()}
        for (body, link), joint in engine.joints.items():  # a joint nothing declares: held as PyBullet's idle motor
            if body != self.robot.body and (body, link) not in held:
                engine.model.dof_frictionloss[int(engine.model.jnt_dofadr[joint])] = UNDECLARED_FRICTION
        self._openings = {(art.body, art.joint): engine.address(art.body, art.joint)[0] for art in self.articulations}

    def _engine(self) -> MujocoEngine:
        assert self.engine is not None
        return self.engine

    def _load_scene(self, config: Any, seed: int) -> tuple[Scene, Pose2D | None]:
        """Load the scene's URDF onto the stage (an MJCF fixture: nothing), then write it and the robot as one
        MuJoCo model, the MJCF fixture's bodies added as MuJoCo reads them."""
        if isinstance(config, MjcfScene):
            scene, start = Scene(MJCF_BODY, [], config.preset, []), None
        else:
            scene, start = super()._load_scene(config, seed)
        client, robot = self.client, self.stage.robot
        for j in range(p.getNumJoints(robot, physicsClientId=client)):  # the model's robot at its joints' zero
            p.resetJointState(robot, j, 0.0, physicsClientId=client)
        inside, parts = _robot_parts(client, robot)
        loaded = [body for body in (p.getBodyUniqueId(i, physicsClientId=client)
                                    for i in range(p.getNumBodies(physicsClientId=client)))
                  if body not in (robot, self.ground)]
        xml = mjcf_model(client, robot, loaded, self.control_dt / MUJOCO_SUBSTEPS, inside, parts, robot_gravcomp=True)
        self.engine = MujocoEngine(_with_fixture(xml, config) if isinstance(config, MjcfScene)
                                   else mujoco.MjModel.from_xml_string(xml))
        mujoco.mj_forward(self.engine.model, self.engine.data)
        if isinstance(config, MjcfScene):
            scene.articulations.append(self._mjcf_articulation(config))
        return scene, start

    def _mjcf_articulation(self, cfg: MjcfScene) -> Articulation:
        """What opens an MJCF fixture, from MuJoCo's reading of the file (checked before the run): its joint, its
        handle's body and the box of that body's collision geoms in its own frame."""
        engine = self._engine()
        model, data = engine.model, engine.data
        joint = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, MJCF_PREFIX + cfg.joint)
        handle = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, MJCF_PREFIX + cfg.handle_body)
        corners = []
        for g in range(model.ngeom):
            if int(model.geom_bodyid[g]) == handle and (model.geom_contype[g] or model.geom_conaffinity[g]):
                centre, half = model.geom_aabb[g][:3], model.geom_aabb[g][3:]
                box = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * half + centre
                rotation = np.empty(9)
                mujoco.mju_quat2Mat(rotation, model.geom_quat[g])
                corners.append(box @ rotation.reshape(3, 3).T + model.geom_pos[g])
        if not corners:
            raise ValueError(f"the handle body {cfg.handle_body!r} has no geom that collides: the fingers could not "
                             "hold it")
        points = np.vstack(corners)
        low, high = points.min(axis=0), points.max(axis=0)
        door = int(model.jnt_type[joint]) == int(mujoco.mjtJoint.mjJNT_HINGE)
        link = engine.attached[int(model.jnt_bodyid[joint])]
        mechanism = Mechanism(MJCF_BODY, link, cfg.joint_friction)
        return Articulation(cfg.joint, ArticulationKind.DOOR if door else ArticulationKind.DRAWER, MJCF_BODY, link,
                            engine.attached[handle], cfg.handle_class, float(model.jnt_range[joint][1]),
                            tuple((high - low) / 2), cfg.handle_friction,
                            data.xaxis[joint].copy() if door else None, data.xanchor[joint].copy() if door else None,
                            tuple((high + low) / 2), mechanism=mechanism)

    def _robot(self, pose: tuple[float, float, float]) -> MobileManipulator:
        """The robot in the MuJoCo model, at ``pose``."""
        engine = self._engine()
        robot_model = MujocoManipulator(self.client, self.stage.robot, pose, engine)
        for joint in robot_model.arm:
            engine.model.dof_armature[robot_model.dof(joint)] = ARMATURE
        return robot_model

    # -- time --------------------------------------------------------------------------------

    def _advance(self) -> tuple[np.ndarray, np.ndarray]:
        engine = self._engine()
        model, data = engine.model, engine.data
        robot = self.robot
        assert isinstance(robot, MujocoManipulator)
        dt = model.opt.timestep
        pushed, load = np.zeros(3), np.zeros(6)
        for _ in range(MUJOCO_SUBSTEPS):
            for mechanism, qpos, dof in self._mechanisms:
                opening, speed = float(data.qpos[qpos]), float(data.qvel[dof])
                model.dof_frictionloss[dof] = mechanism.hold(opening)
                data.qfrc_applied[dof] = mechanism.drive(opening, speed)
            robot.before_substep(dt)
            mujoco.mj_step(model, data)
            pushed += self._contact_force()
            load += data.sensordata[:6]
        return pushed / MUJOCO_SUBSTEPS, load / MUJOCO_SUBSTEPS

    def close(self) -> None:
        if self.engine is not None:
            self.engine.close()
        super().close()

    # -- contacts ----------------------------------------------------------------------------

    def _contacts(self):
        """Each contact now: (owner of the robot's geom, owner of the other's, MuJoCo's index, sign of the force
        on the robot), for contacts that touch the robot."""
        engine = self._engine()
        data, owners = engine.data, engine.owners
        robot = self.robot.body
        for i in range(data.ncon):
            contact = data.contact[i]
            first, second = owners[contact.geom1], owners[contact.geom2]
            if first is not None and first.body == robot:
                yield first, second, i, -1.0
            elif second is not None and second.body == robot:
                yield second, first, i, 1.0

    def _contact_force(self) -> np.ndarray:
        engine = self._engine()
        total, wrench = np.zeros(3), np.zeros(6)
        for _, other, i, sign in self._contacts():
            if other is None or other.body not in self._furniture:
                continue
            mujoco.mj_contactForce(engine.model, engine.data, i, wrench)
            frame = engine.data.contact[i].frame.reshape(3, 3)
            total += sign * (frame.T @ wrench[:3])
        return total

    def _body_contacts(self) -> set[tuple[str, int]]:
        touching = set()
        for mine, other, _, _ in self._contacts():
            if other is not None and mine.link not in self._hand_links:
                touching.add(("base" if mine.link in self._base_links else "arm", other.body))
        return touching

    def _held_now(self) -> Articulation | None:
        if self.robot.finger_gap() <= 0.004:
            return None
        touched: dict[int, set[tuple[int, int]]] = {link: set() for link in self._finger_links}
        for mine, other, _, _ in self._contacts():
            if other is not None and mine.link in touched:
                touched[mine.link].add((other.body, other.link))
        both = set.intersection(*touched.values())
        for key in both:
            if key in self._handles:
                return self._handles[key]
        return None

    def _fingers_still(self) -> bool:
        return all(abs(s[1]) < FINGERS_STILL for s in self.robot.joint_feedback(self.robot.fingers))

    # -- probes ------------------------------------------------------------------------------

    def opening(self, art: Articulation | None = None) -> float:
        art = art or self.target
        return float(self._engine().data.qpos[self._openings[(art.body, art.joint)]])

    def handle_box(self, art: Articulation) -> OrientedBox:
        engine = self._engine()
        body = engine.body(art.body, art.handle_link)
        rotation = engine.data.xmat[body].reshape(3, 3).copy()
        return OrientedBox(engine.data.xpos[body] + rotation @ np.array(art.handle_offset), rotation,
                           np.array(art.handle_half))

    def _visual_shapes_of(self, body_name: str, body: int) -> list[VisualShape]:
        if body != MJCF_BODY:
            return super()._visual_shapes_of(body_name, body)
        model = self._engine().model  # an MJCF fixture's shapes, as MuJoCo reads them
        kinds = {int(mujoco.mjtGeom.mjGEOM_BOX): "box", int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
                 int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere"}
        shapes = []
        for g, owner in enumerate(self._engine().owners):
            kind = kinds.get(int(model.geom_type[g]))
            if owner is None or owner.body != MJCF_BODY or kind is None:
                continue
            half = model.geom_size[g]
            size = {"box": tuple(2 * float(v) for v in half), "cylinder": (2 * float(half[1]), float(half[0])),
                    "sphere": (float(half[0]),)}[kind]
            name = model.body(int(model.geom_bodyid[g])).name.removeprefix(MJCF_PREFIX)
            x, y, z = (float(v) for v in model.geom_pos[g])
            qx, qy, qz, qw = (float(v) for v in quaternion_xyzw(model.geom_quat[g]))
            r, gr, b, a = (float(v) for v in (model.mat_rgba[model.geom_matid[g]] if model.geom_matid[g] >= 0
                                              else model.geom_rgba[g]))
            shapes.append(VisualShape(MJCF_BODY, owner.link, f"{body_name}/{name}", kind, size, "", (x, y, z),
                                      (qx, qy, qz, qw), (r, gr, b, a)))
        return shapes

    def link_poses(self, links: list[tuple[int, int]]) -> tuple[np.ndarray, np.ndarray]:
        engine = self._engine()
        positions, quaternions = np.zeros((len(links), 3)), np.zeros((len(links), 4))
        for i, (body, link) in enumerate(links):
            index = engine.body(body, link)
            positions[i], quaternions[i] = engine.data.xpos[index], quaternion_xyzw(engine.data.xquat[index])
        return positions, quaternions

    def camera_frame(self) -> Frame:
        """Render the head camera through MuJoCo's renderer (colour, depth, and each pixel's geom for the
        segmentation, ground truth)."""
        engine = self._engine()
        camera = self.camera
        if engine.renderer is None:
            if os.environ.get("MUJOCO_GL") not in ("egl", "osmesa") and not os.environ.get("DISPLAY"):
                raise RuntimeError("MuJoCo was imported before handlebt, with no display and no MUJOCO_GL: set "
                                   "MUJOCO_GL=egl (headless rendering) before importing it")
            engine.renderer = mujoco.Renderer(engine.model, camera.height, camera.width)
        renderer, data = engine.renderer, engine.data
        renderer.update_scene(data, camera="head")
        rgb = renderer.render().copy()
        renderer.enable_depth_rendering()
        renderer.update_scene(data, camera="head")
        depth = renderer.render().astype(np.float32)
        renderer.disable_depth_rendering()
        renderer.enable_segmentation_rendering()
        renderer.update_scene(data, camera="head")
        segmentation = renderer.render()
        renderer.disable_segmentation_rendering()
        depth = np.where((depth <= NEAR) | (depth >= FAR), FAR, depth).astype(np.float32)
        geoms = segmentation[:, :, 0]
        is_geom = (segmentation[:, :, 1] == int(mujoco.mjtObj.mjOBJ_GEOM)) & (geoms >= 0)
        labels = np.where(is_geom, engine.segments[np.clip(geoms, 0, engine.model.ngeom)], -1)
        position, orientation = self.robot.link_pose(self.robot.camera_link)
        rotation = np.array(p.getMatrixFromQuaternion(orientation.tolist())).reshape(3, 3)
        forward, left, up = rotation[:, 0], rotation[:, 1], rotation[:, 2]
        camera_to_world = np.eye(4)
        camera_to_world[:3, :3] = np.column_stack([-left, -up, forward])
        camera_to_world[:3, 3] = position
        fy = camera.intrinsics[1, 1]
        intrinsics = np.array([[fy, 0.0, (camera.width - 1) / 2], [0.0, fy, (camera.height - 1) / 2], [0.0, 0.0, 1.0]])
        return Frame(rgb, depth, labels, intrinsics, camera_to_world)


def build_mujoco_world(scene: dict[str, Any], seed: int, gui: bool = False,
                       sensors: SensorModel = REALISTIC) -> MujocoWorld:
    """The MuJoCo world a ``scene:`` block (already validated) and a seed describe (see ``build_world``)."""
    return MujocoWorld(scene_from_dict(scene, seed), seed, gui=gui, sensors=sensors)


__all__ = ["MUJOCO_SUBSTEPS", "SUBSTEPS", "MujocoWorld", "build_mujoco_world", "mujoco"]
