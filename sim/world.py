"""The simulated world an episode runs in: physics client, scene, robot, camera and probes.

Use ``build_world`` with a ``scene:`` block and a seed; the same block and seed always build
the same world (on a ``Stage`` the process's last world left, the robot already loaded,
or on a new one: the same either way). The probes (contacts, finger gap, opening, handle box) are ground truth: the
``Referee`` scores from them; whether a grasp holds is decided by PyBullet's
contacts and friction alone.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from handlebt.models.geometry import OrientedBox
from handlebt.models.task import EpisodeReport, GraspAttempt
from handlebt.sim.bullet import p
from handlebt.sim.camera import Frame, HeadCamera
from handlebt.sim.kitchen import build_kitchen
from handlebt.sim.placement import Pose2D
from handlebt.sim.referee import Referee
from handlebt.sim.robot import MobileManipulator
from handlebt.sim.robot_interface import DriverFaults, Odometry, SensorFaults, robot_interface
from handlebt.sim.scene_config import KitchenScene, scene_from_dict
from handlebt.sim.scenes import Articulation, Scene, build_scene
from handlebt.sim.self_calibration import camera_correction
from handlebt.sim.sensors import REALISTIC, SensorModel, SensorState, sensor_model, travelled
from handlebt.sim.stage import PHYSICS_HZ, WRIST_SENSOR_JOINT, acquire_stage, release_stage
from handlebt.sim.visual_meshes import VisualMesh

SUBSTEPS = 4  # one control step = 1/60 s
HAND_LINKS = ("panda_link8", "panda_hand", "panda_leftfinger", "panda_rightfinger", "panda_grasptarget")
BASE_LINKS = ("base_x_link", "base_y_link", "base_link", "head_camera")
FINGERS_STILL = 0.02  # m/s: fingers slower than this have stopped closing (or opening)


@dataclass(frozen=True)
class HandleLabel:
    """Ground truth for one handle in view: its segmentation id, class, and what it opens (if anything)."""

    segment: int
    handle_class: str
    articulation: str | None  # None for visual-only decoys


class GroundTruth:
    """Which pixels of the robot's last camera frame belong to which handle: the oracle detector's truth."""

    def __init__(self, world: SimWorld):
        self._world = world

    def handle_pixels(self) -> list[tuple[str, np.ndarray]]:
        segmentation = self._world._last_segmentation
        if segmentation is None:
            return []
        return [(label.handle_class, segmentation == label.segment) for label in self._world.handle_labels()]


GEOMETRY = {p.GEOM_BOX: "box", p.GEOM_CYLINDER: "cylinder", p.GEOM_SPHERE: "sphere", p.GEOM_MESH: "mesh"}


@dataclass(frozen=True)
class VisualShape:
    """One visual shape of a link, for drawing the world elsewhere (a recording, a viewer)."""

    body: int
    link: int  # -1: the body's base
    name: str  # "robot/panda_link3", "drawer/handle0": body, then link
    geometry: str  # box (size: full extents), cylinder (length, radius), sphere (radius), mesh (scale)
    size: tuple[float, ...]
    mesh: str  # the mesh file for meshes, else ""
    position: tuple[float, float, float]  # in the link's frame
    quaternion: tuple[float, float, float, float]
    rgba: tuple[float, float, float, float]


class SimWorld:
    """One PyBullet world in DIRECT mode (or GUI), advanced one control step at a time."""

    control_dt = SUBSTEPS / PHYSICS_HZ
    engine_name = "pybullet"
    draws_robot_as_modelled = True  # its camera sees the robot's arm where the robot's own model puts it: the robot
    # can calibrate its camera against it (``handlebt.sim.self_calibration``)

    def __init__(self, config: Any, seed: int, gui: bool = False, sensors: SensorModel = REALISTIC):
        self.config = config
        self.seed = seed
        self.gui = gui
        self.stage = acquire_stage(gui)
        self.client = self.stage.client
        self.ground = self.stage.ground
        self.scene, room_start = self._load_scene(config, seed)
        self.articulations = self.scene.articulations
        if room_start is not None:  # a room: the robot starts where its layout puts it
            self.target: Articulation = self.articulations[0]
            self.nominal_base = np.array(room_start)
            start = self.nominal_base
        else:  # one fixture: the robot starts near where it would stand to open it
            self.target = self.articulations[len(self.articulations) // 2]
            self.nominal_base = self.nominal_base_pose(self.target)
            start = self.nominal_base + np.array([config.start_dx, config.start_dy, np.radians(config.start_yaw)])
        pose = (float(start[0]), float(start[1]), float(start[2]))
        self.robot = self._robot(pose)
        self.camera = HeadCamera()
        self.odometry = Odometry(self.robot.base_pose)
        self.sensor_faults = SensorFaults()
        self.driver_faults = DriverFaults()
        self.sensors = self._senses(sensors, seed)
        self._last_segmentation: np.ndarray | None = None
        self._interface: Any = None
        self.sim_time = 0.0
        self.steps = 0
        self.held_ticks = {art.name: 0 for art in self.articulations}
        self.held: Articulation | None = None
        self.stall_rate, self.stall_time, self.stalled_until, self.stalls = 0.0, 1.0, -1.0, 0
        self.fault_rng = np.random.default_rng(0)  # inject_faults replaces it; drawn from at a fault's rate only
        self.wrist_joint = self.robot.joint_index[WRIST_SENSOR_JOINT]
        self.wrist_load = np.zeros(6)  # the wrist's true load over the last control step (none before the first)
        self._handle_bodies = tuple(sorted({art.body for art in self.articulations}))
        links = self.robot.link_index
        self._hand_links = frozenset(links[name] for name in HAND_LINKS)
        self._base_links = frozenset(links[name] for name in BASE_LINKS)
        self.furniture = tuple(sorted({self.scene.body, *self.scene.fixtures, *(a.body for a in self.articulations)}))
        self.referee = Referee(self)

    # -- time --------------------------------------------------------------------------------

    def inject_faults(self, faults: dict[str, Any], rng: np.random.Generator) -> None:
        """Make IK fail for a fraction of reach targets, the controllers freeze now and then, the robot's senses
        err (odometry drift, force-torque noise, a camera pose that is off) and its driver fail (stale and
        dropped frames, refused commands, a clipping wrist sensor)."""
        self.fault_rng = rng
        self.robot.ik_failure_rate, self.robot.fault_rng = faults.get("ik_failure", 0.0), rng
        self.stall_rate, self.stall_time = faults.get("stall", 0.0), faults.get("stall_time", 1.0)
        camera_error = np.eye(4)
        level = faults.get("camera_pose_error", 0.0)
        if level > 0:
            camera_error[:3, :3] = Rotation.from_rotvec(rng.normal(0.0, level, 3)).as_matrix()
            camera_error[:3, 3] = rng.normal(0.0, level, 3)
        self.sensor_faults = SensorFaults(faults.get("odometry_noise", 0.0), faults.get("ft_noise", 0.0),
                                          camera_error, rng)
        self.driver_faults = DriverFaults(faults.get("stale_frame", 0.0), faults.get("dropped_frame", 0.0),
                                          faults.get("driver_error", 0.0), faults.get("ft_saturation"), rng)
        self._interface = None

    def use_sensors(self, model: SensorModel | dict[str, Any]) -> None:
        """Give the robot senses like ``model`` (or a validated ``sensors:`` block; the world is built with the
        realistic ones) for this episode, its per-robot errors drawn from the world's seed. Call before the
        episode's first step."""
        self.sensors = self._senses(model if isinstance(model, SensorModel) else sensor_model(model), self.seed)
        self._interface = None

    def _senses(self, model: SensorModel, seed: int) -> SensorState:
        """The senses of ``model`` for an episode of ``seed``, with the camera correction the robot's own
        calibration found (``handlebt.sim.self_calibration``: once per robot and engine in a process)."""
        senses = SensorState(model, seed)
        if self.draws_robot_as_modelled:
            senses.camera_correction = camera_correction(type(self), model)
        return senses

    @property
    def odometry_drifts(self) -> bool:
        """Whether the robot's odometry frame leaves the world's (the sensor model's base errors, or a fault)."""
        return self.sensors.drifting or self.sensor_faults.odometry_noise > 0

    def odometry_to_world(self, point: Any) -> np.ndarray:
        """A point the robot gave in its odometry frame, in the world's (ground truth, for the referee)."""
        return (self.odometry.world_from_odom @ np.append(np.asarray(point, dtype=float), 1.0))[:3]

    def robot_interface(self) -> Any:
        """What the skills act through: the robot's senses, kinematic model and commands, no ground truth."""
        if self._interface is None:
            self._interface = robot_interface(self)
        return self._interface

    def ground_truth(self) -> GroundTruth:
        """The simulator's truth about the last camera frame, for the oracle detector (an ablation)."""
        return GroundTruth(self)

    def _load_scene(self, config: Any, seed: int) -> tuple[Scene, Pose2D | None]:
        """Load the scene onto the stage: the scene, and where the robot starts in a room (None for one fixture,
        whose start is drawn beside it)."""
        if isinstance(config, KitchenScene):
            return build_kitchen(config, self.client, seed)
        return build_scene(config, self.client), None

    def _robot(self, pose: tuple[float, float, float]) -> MobileManipulator:
        """The robot, reset to stand at ``pose`` (the scene is built)."""
        return MobileManipulator(self.client, self.stage.robot, pose)

    def _advance(self) -> tuple[np.ndarray, np.ndarray]:
        """Step physics through one control step: the mean net force (N, world) the furniture exerted on the robot,
        and the wrist's mean true load (its joint's reaction, N and N·m)."""
        pushed, load = np.zeros(3), np.zeros(6)
        for _ in range(SUBSTEPS):
            for mechanism in self.scene.mechanisms:  # what holds and springs the doors and drawers, as they are now
                mechanism.apply(self.client)
            p.stepSimulation(physicsClientId=self.client)
            pushed += self._contact_force()
            load += p.getJointState(self.robot.body, self.wrist_joint, physicsClientId=self.client)[2]
        return pushed / SUBSTEPS, load / SUBSTEPS

    def step(self) -> None:
        if self.stall_rate > 0:
            self._maybe_stall()
        pushed, load = self._advance()
        self.referee.felt(float(np.linalg.norm(pushed)))
        self.referee.touching(self._body_contacts())
        # a force-torque sensor low-passes what it measures (its anti-aliasing filter): the control step's mean,
        # not the last substep's reaction, which can swing sign from one substep to the next while a grip sticks
        self.wrist_load = load
        self.robot.after_physics_step()
        self.steps += SUBSTEPS
        self.sim_time += self.control_dt
        if self.odometry_drifts:
            self.odometry.update(self.robot.base_pose, self._sense_step)
        self.held = self._held_now()
        if self.held is not None and self._fingers_still():  # a hold, not a touch while the fingers close
            self.held_ticks[self.held.name] += 1

    def _sense_step(self, true_step: np.ndarray) -> np.ndarray:
        """What the odometry makes of a true step of the base: the sensor model's errors, then a fault's."""
        sensed = self.sensors.odometry_step(true_step)
        noise = self.sensor_faults.odometry_noise
        if noise > 0:  # the fault's draws on the fault's own stream
            sensed = sensed + self.sensor_faults.rng.normal(0.0, noise * travelled(true_step), 3)
        return sensed

    def _maybe_stall(self) -> None:
        """While stalled, every joint holds where it is, whatever was commanded."""
        if self.sim_time >= self.stalled_until and self.fault_rng.random() < self.stall_rate * self.control_dt:
            self.stalled_until = self.sim_time + self.stall_time
            self.stalls += 1
        if self.sim_time < self.stalled_until:
            self.robot.command_arm(self.robot.arm_positions)
            self.robot.command_base(self.robot.base_pose)

    def close(self) -> None:
        if self.client is not None and p.isConnected(self.client):
            self.robot.close()
            release_stage(self.stage)
        self.client = None  # type: ignore[assignment]

    # -- geometry ----------------------------------------------------------------------------

    def nominal_base_pose(self, art: Articulation) -> np.ndarray:
        """Where the robot stands to grasp ``art``: facing +x, in line with the handle."""
        box = self.handle_box(art)
        return np.array([0.0, box.centre[1], 0.0])

    def handle_box(self, art: Articulation) -> OrientedBox:
        """The true handle box (ground truth), in the handle frame."""
        state = p.getLinkState(art.body, art.handle_link, computeForwardKinematics=True,
                               physicsClientId=self.client)
        rotation = Rotation.from_quat(state[5]).as_matrix()
        return OrientedBox(np.array(state[4]) + rotation @ np.array(art.handle_offset), rotation,
                           np.array(art.handle_half))

    def handle_labels(self) -> list[HandleLabel]:
        """Every handle link with its class: the oracle detector's ground truth."""
        labels = [HandleLabel(art.body + ((art.handle_link + 1) << 24), art.handle_class, art.name)
                  for art in self.articulations]
        labels += [HandleLabel(d.body + ((d.link + 1) << 24), d.handle_class, None) for d in self.scene.decoys]
        return labels

    def visual_shapes(self) -> list[VisualShape]:
        """Every visual shape of the robot and the scene (meshes by file)."""
        shapes = []
        for body_name, body in (("robot", self.robot.body), *self.scene.drawn_bodies()):
            shapes += self._visual_shapes_of(body_name, body)
        return shapes

    def _visual_shapes_of(self, body_name: str, body: int) -> list[VisualShape]:
        names = {-1: p.getBodyInfo(body, physicsClientId=self.client)[0].decode(errors="replace")}
        for j in range(p.getNumJoints(body, physicsClientId=self.client)):
            names[j] = p.getJointInfo(body, j, physicsClientId=self.client)[12].decode(errors="replace")
        shapes = []
        for data in p.getVisualShapeData(body, physicsClientId=self.client):
            geometry = GEOMETRY.get(data[2])
            if geometry is None:
                continue
            size = tuple(float(v) for v in data[3])
            if geometry == "cylinder":
                size = size[:2]
            elif geometry == "sphere":
                size = size[:1]
            link = int(data[1])
            shapes.append(VisualShape(body, link, f"{body_name}/{names[link]}", geometry, size,
                                      data[4].decode(errors="replace"), tuple(data[5]), tuple(data[6]),
                                      tuple(data[7])))
        return shapes

    def link_poses(self, links: list[tuple[int, int]]) -> tuple[np.ndarray, np.ndarray]:
        """World positions (N×3) and quaternions (N×4, x y z w) of ``(body, link)`` frames (-1: the base)."""
        positions, quaternions = np.zeros((len(links), 3)), np.zeros((len(links), 4))
        by_body: dict[int, list[int]] = {}
        for i, (body, link) in enumerate(links):
            if link < 0:
                positions[i], quaternions[i] = p.getBasePositionAndOrientation(body, physicsClientId=self.client)
            else:
                by_body.setdefault(body, []).append(i)
        for body, rows in by_body.items():  # one query per body
            states = p.getLinkStates(body, [links[i][1] for i in rows], computeForwardKinematics=True,
                                     physicsClientId=self.client)
            for i, state in zip(rows, states, strict=True):
                positions[i], quaternions[i] = state[4], state[5]
        return positions, quaternions

    def camera_frame(self) -> Frame:
        """Render the head camera (~10 ms at 320×240 for a drawer scene), posed truly, with its segmentation
        (ground truth)."""
        position, orientation = self.robot.link_pose(self.robot.camera_link)
        unseen = self._robot_meshes_out_of_view(position, orientation)
        for mesh in unseen:  # TinyRenderer draws every triangle it is given; these would colour no pixel
            p.changeVisualShape(self.robot.body, mesh.link, rgbaColor=(0, 0, 0, 0), physicsClientId=self.client)
        try:
            return self.camera.capture(self.client, position, orientation, floor=self.stage.floor)
        finally:
            for mesh in unseen:
                p.changeVisualShape(self.robot.body, mesh.link, rgbaColor=mesh.colour, physicsClientId=self.client)

    def _robot_meshes_out_of_view(self, position: np.ndarray, orientation: np.ndarray) -> list[VisualMesh]:
        """The robot's mesh links that lie wholly out of the camera's view (their outlines, placed by the
        links' poses now)."""
        meshes = self.robot.meshes
        poses = self.link_poses([(self.robot.body, mesh.link) for mesh in meshes])
        return [mesh for mesh, link_position, link_orientation in zip(meshes, *poses, strict=True)
                if not self.camera.may_see(position, orientation,
                                           link_position + Rotation.from_quat(link_orientation).apply(mesh.outline))]

    def capture(self) -> Frame:
        """Render the head camera for the robot; keep the segmentation for the oracle (ground truth)."""
        frame = self.camera_frame()
        self._last_segmentation = frame.segmentation
        return frame

    # -- probes ------------------------------------------------------------------------------

    def opening(self, art: Articulation | None = None) -> float:
        """How far ``art`` is open: metres for drawers, radians for doors."""
        art = art or self.target
        return float(p.getJointState(art.body, art.joint, physicsClientId=self.client)[0])

    def is_grasped(self, art: Articulation | None = None) -> bool:
        """Both fingers touch the bar and the fingers are not closed on nothing (queried now; ``held`` is
        the same fact as of the last step)."""
        return self._held_now() is (art or self.target)

    def _fingers_still(self) -> bool:
        states = p.getJointStates(self.robot.body, self.robot.fingers, physicsClientId=self.client)
        return all(abs(s[1]) < FINGERS_STILL for s in states)

    def _held_now(self) -> Articulation | None:
        """The articulation whose handle both fingers touch now (two contact queries for all handles)."""
        if self.robot.finger_gap() <= 0.004:
            return None
        for body in self._handle_bodies:
            left, right = ({c[4] for c in finger} for finger in self.robot.contacts_with(body))
            for art in self.articulations:
                if art.body == body and art.handle_link in left and art.handle_link in right:
                    return art
        return None

    def _contact_force(self) -> np.ndarray:
        """The net force (N, world) the furniture exerts on the robot now, over every contact (ground truth)."""
        total = np.zeros(3)
        for body in self.furniture:
            for contact in p.getContactPoints(bodyA=self.robot.body, bodyB=body, physicsClientId=self.client):
                total += (contact[9] * np.asarray(contact[7]) + contact[10] * np.asarray(contact[11])
                          + contact[12] * np.asarray(contact[13]))
        return total

    def _body_contacts(self) -> set[tuple[str, int]]:
        """What the robot's base and arm touch now besides the floor (its hand's touches are its work), by part and
        body (ground truth)."""
        touching = set()
        for contact in p.getContactPoints(bodyA=self.robot.body, physicsClientId=self.client):
            body, link = contact[2], contact[3]
            if body != self.ground and link not in self._hand_links:
                touching.add(("base" if link in self._base_links else "arm", body))
        return touching

    def openings(self) -> dict[str, float]:
        """How far each articulation is open, by name (metres or radians)."""
        return {art.name: self.opening(art) for art in self.articulations}

    # -- the referee ---------------------------------------------------------------------------

    def attempt_started(self, attempt: GraspAttempt) -> None:
        """A skill began a grasp attempt (its point in the robot's odometry frame): the referee scores it from
        ground truth, in the world's frame, when it is over."""
        self.referee.attempt_started(attempt, self.odometry_to_world(attempt.world))

    def report(self) -> EpisodeReport:
        """The referee's account of the episode (call it once the episode has ended)."""
        return self.referee.report()


def build_world(scene: dict[str, Any], seed: int, gui: bool = False, sensors: SensorModel = REALISTIC) -> SimWorld:
    """The world a ``scene:`` block (already validated) and a seed describe, the robot sensing it as
    ``sensors`` says (realistic unless told)."""
    return SimWorld(scene_from_dict(scene, seed), seed, gui=gui, sensors=sensors)
