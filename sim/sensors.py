"""The robot's senses as real ones are: a noisy, holed RGB-D camera, quantised encoders, a drifting wrist
force-torque sensor, a base whose odometry is off by a few per cent, a camera calibration slightly wrong.

Use ``sensor_model`` to turn a tree's ``sensors:`` block (or ``--sensors ideal|realistic``) into a
``SensorModel``, and ``SensorState`` (``SimWorld.use_sensors``) for one episode's draws of it: the
per-robot errors (calibration, force-torque bias, the base's scale error) are drawn once from the
episode's seed, on a stream of their own, so the physics and the faults draw what they always drew.
Every field is declared once, here: its metadata gives its description, unit, range and its value in the
``ideal`` profile (the world as it was before the realistic one, an ablation). Faults
(``handlebt.executive.core.faults``) act on top. Importing this module does not import PyBullet.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

PROFILES = ("realistic", "ideal")
DEFAULT_PROFILE = "realistic"


SENSES = ("depth", "colour", "encoders", "wrist", "base", "camera")
"""What each sensor parameter is of: the depth image, the colour image, the arm's and fingers' encoders, the wrist
force-torque sensor, the base's motion and odometry, the head camera's calibration."""


def _f(default: Any, ideal: Any, doc: str, *, sense: str, unit: str = "", lo: float | None = None,
       hi: float | None = None) -> Any:
    """A sensor parameter of ``sense`` (one of ``SENSES``): its realistic default, its value in the ideal profile."""
    if sense not in SENSES:
        raise ValueError(f"sense {sense!r} is not one of {SENSES}")
    return field(default=default, metadata={"doc": doc, "unit": unit, "min": lo, "max": hi, "ideal": ideal,
                                            "sense": sense})


@dataclass(frozen=True)
class SensorModel:
    """How far each of the robot's senses is from the truth (``profile: realistic``: like the paper's robot's).

    The depth camera follows an active structured-light RGB-D camera of the HSR's class (Asus Xtion PRO
    Live, PrimeSense Carmine 1.09): axial noise σ_z = 1.2 mm + 1.9 mm·(z − 0.4 m)² + 0.1 mm/√z ·
    θ²/(π/2 − θ)² at incidence θ, lateral noise at edges of about 0.8 px, both from Nguyen, Izadi & Lovell
    (2012, "Modeling Kinect sensor noise for improved 3D reconstruction and tracking"); depth from disparity
    quantised to 1/8 pixel on a 580 px focal length and 7.5 cm projector baseline (Khoshelham & Elberink 2012,
    "Accuracy and resolution of Kinect depth data"), so steps of ~2.9 mm at 1 m; no reading where the
    projector's pattern is shadowed beside a nearer edge, on grazing surfaces, or outside the working range.
    Colour follows the EMVA 1288 linear camera model (shot and read noise), with a per-frame auto-exposure and
    white balance error. Encoders and the wrist sensor follow a Franka Panda's and an ATI Mini45's datasheets;
    the base a holonomic base's wheel odometry (a few per cent of the distance driven).
    """

    profile: str = field(default=DEFAULT_PROFILE, metadata={
        "doc": "Which profile the fields not written take their values from: realistic (like a real robot's "
               "senses) or ideal (exact: the world before 0.3, an ablation).", "choices": PROFILES, "ideal": "ideal"})
    depth_noise: float = _f(1.0, 0.0, "Scale of the depth camera's axial and lateral noise (1: the Xtion's, as "
                                      "Nguyen et al. 2012 measured it; 0: none).", lo=0.0, hi=5.0, sense="depth")
    depth_near: float = _f(0.45, 0.05, "Nearest depth the camera reads; nearer surfaces have no depth (the Xtion "
                                       "reads from about 0.45 m; its datasheet says 0.8 m).", unit="m", lo=0.05,
                           hi=1.0, sense="depth")
    depth_far: float = _f(3.5, 6.0, "Farthest depth the camera reads (the Xtion's datasheet).", unit="m", lo=1.0,
                          hi=6.0, sense="depth")
    disparity_step: float = _f(0.125, 0.0, "Resolution of the camera's disparity on its 580 px focal length "
                                           "(the Kinect's and Xtion's: 1/8 pixel; 0: depth unquantised).",
                               unit="px", lo=0.0, hi=1.0, sense="depth")
    projector_baseline: float = _f(0.075, 0.0, "Distance from the camera to its pattern projector (the Xtion's "
                                               "7.5 cm): beside a nearer edge, where the projector cannot see, "
                                               "there is no depth (0: no shadows).", unit="m", lo=0.0, hi=0.2,
                                               sense="depth")
    grazing_limit: float = _f(78.0, 90.0, "Surfaces seen at a larger angle of incidence than this return no "
                                          "depth (90: every surface reads).", unit="deg", lo=45.0, hi=90.0,
                                          sense="depth")
    colour_noise: float = _f(2.5, 0.0, "Standard deviation of the colour camera's read and shot noise at "
                                       "mid-grey.", unit="DN", lo=0.0, hi=20.0, sense="colour")
    exposure_error: float = _f(0.12, 0.0, "Standard deviation of each frame's auto-exposure error, in stops.",
                               unit="EV", lo=0.0, hi=1.0, sense="colour")
    white_balance_error: float = _f(0.04, 0.0, "Standard deviation of each frame's white balance error, per "
                                               "colour channel's gain.", lo=0.0, hi=0.3, sense="colour")
    joint_noise: float = _f(5e-5, 0.0, "Standard deviation of each arm joint's position reading (a Panda's "
                                       "joint sensors: well under 0.1 mrad).", unit="rad", lo=0.0, hi=0.01,
                                       sense="encoders")
    finger_resolution: float = _f(1e-4, 0.0, "Resolution of each finger's position reading (its motor's encoder "
                                             "through the gripper's drive: 0.1 mm).", unit="m", lo=0.0, hi=0.005,
                                             sense="encoders")
    ft_noise: float = _f(0.15, 0.0, "Standard deviation of each force reading of the wrist sensor (an ATI "
                                    "Mini45's noise; torques: a hundredth of it, in N·m).", unit="N", lo=0.0,
                         hi=10.0, sense="wrist")
    ft_bias: float = _f(2.0, 0.0, "Standard deviation of the wrist sensor's offset when an episode starts (a "
                                  "skill that uses it tares it first).", unit="N", lo=0.0, hi=20.0, sense="wrist")
    ft_drift: float = _f(0.05, 0.0, "How fast the wrist sensor's offset wanders (a random walk).", unit="N/√s",
                         lo=0.0, hi=2.0, sense="wrist")
    ft_range: float = _f(580.0, 0.0, "The wrist sensor's rated force range on each axis: a larger load reads as "
                                     "this (an ATI Mini45 in its SI-580-20 calibration; 0: it never clips).",
                         unit="N", lo=0.0, hi=10000.0, sense="wrist")
    ft_torque_range: float = _f(20.0, 0.0, "The wrist sensor's rated torque range on each axis (the SI-580-20's "
                                           "20 N·m; 0: it never clips).", unit="N·m", lo=0.0, hi=1000.0, sense="wrist")
    base_scale_error: float = _f(0.03, 0.0, "Standard deviation of the base's scale error (wheel radii, slip): "
                                            "it travels this fraction more or less than its odometry says, drawn "
                                            "once per episode.", lo=0.0, hi=0.2, sense="base")
    base_yaw_error: float = _f(0.03, 0.0, "Standard deviation of the base's turning scale error: it turns this "
                                          "fraction more or less than its odometry says.", lo=0.0, hi=0.2, sense="base")
    odometry_drift: float = _f(0.01, 0.0, "Random error of the base's odometry per metre driven (m/m in x and y, "
                                          "rad/m in yaw), on top of the scale errors.", unit="m/m", lo=0.0, hi=0.5,
                                          sense="base")
    camera_offset: float = _f(0.003, 0.0, "Standard deviation of the head camera's calibration error in each "
                                          "position axis (drawn for each robot: the same in all its episodes).",
                              unit="m", lo=0.0, hi=0.05, sense="camera")
    camera_tilt: float = _f(0.3, 0.0, "Standard deviation of the head camera's calibration error about each "
                                      "axis (drawn for each robot).", unit="deg", lo=0.0, hi=5.0, sense="camera")
    self_calibration: bool = _f(True, False, "Whether the robot calibrates its head camera against its own arm "
                                             "before its first episode (it holds the arm in six postures in view "
                                             "and fits the camera's pose to where its model and encoders put the "
                                             "arm): what remains of the calibration errors above is then what its "
                                             "depth and joints' noise leave (false: the errors stay whole).",
                                             sense="camera")
    robot: int = field(default=0, metadata={
        "doc": "Which robot of a fleet: its calibration errors are drawn from this number, the same in every "
               "episode it runs (the errors that change from episode to episode are drawn from the episode's seed).",
        "min": 0, "max": 2**31 - 1, "ideal": 0})

    @property
    def ideal(self) -> bool:
        """Whether every sense is exact."""
        return all(getattr(self, f.name) == f.metadata["ideal"] for f in dataclasses.fields(self)
                   if f.name not in ("profile", "robot"))

    def to_json(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


def sensor_fields() -> dict[str, dataclasses.Field]:
    return {f.name: f for f in dataclasses.fields(SensorModel)}


def sensor_model(block: dict[str, Any] | None = None, profile: str | None = None) -> SensorModel:
    """The sensor model a ``sensors:`` block (assumed validated) describes; ``profile`` (``--sensors``), when
    given, replaces the block's. Fields the block does not write take the profile's values."""
    values = dict(block or {})
    chosen = profile or values.get("profile", DEFAULT_PROFILE)
    if chosen not in PROFILES:
        raise ValueError(f"unknown sensor profile {chosen!r}; expected one of {', '.join(PROFILES)}")
    values["profile"] = chosen
    for name, spec in sensor_fields().items():
        if name not in values:
            values[name] = spec.metadata["ideal"] if chosen == "ideal" else spec.default
    unknown = set(values) - set(sensor_fields())
    if unknown:
        raise ValueError(f"unknown sensor parameters: {', '.join(sorted(unknown))}")
    return SensorModel(**values)


REALISTIC = sensor_model()
IDEAL = sensor_model(profile="ideal")

NATIVE_FOCAL = 580.0  # px: the Xtion's depth camera at 640×480, on which its disparity is quantised
LATERAL_PX = 0.8  # px: Nguyen et al.'s lateral noise, near-constant with range at moderate incidence
SHADOW_REACH = 24  # px: the farthest a shadow is searched for beside an edge


def sensor_rng(seed: int | tuple[int, ...]) -> np.random.Generator:
    """The episode's stream of sensor draws, apart from the physics', the scene's and the faults'."""
    return np.random.default_rng([*np.atleast_1d(seed).tolist(), 0x5E45])


def travelled(step: np.ndarray) -> float:
    """How far a planar step (dx, dy, dyaw) moved the base, for drift per metre: its distance, and a turn
    counted as 0.3 m per radian (the wheels' travel on a base of that radius)."""
    return float(np.hypot(step[0], step[1]) + 0.3 * abs(step[2]))


def sensed(frame: Any, senses: SensorState) -> Any:
    """A rendered ``handlebt.sim.camera.Frame`` with its images as the camera delivers them (its pose untouched)."""
    if senses.model.ideal:
        return frame
    return dataclasses.replace(frame, rgb=senses.colour(frame.rgb),
                               depth=senses.depth(frame.depth, float(frame.intrinsics[1, 1]), frame.far))


class SensorState:
    """One episode's senses: the model, the robot's calibration errors, the episode's errors (the force-torque
    sensor's offset, the base's scale errors), and what drifts with time."""

    def __init__(self, model: SensorModel, seed: int | tuple[int, ...]):
        from scipy.spatial.transform import Rotation  # here: the CLI's parser reads this module's PROFILES

        self.model = model
        calibration = np.random.default_rng([model.robot, 0xCA1B])  # the robot's own, whatever the episode
        self.camera_error = np.eye(4)  # the camera's calibrated pose in its true one's frame
        self.camera_error[:3, :3] = Rotation.from_rotvec(
            calibration.normal(0.0, np.radians(model.camera_tilt), 3)).as_matrix()
        self.camera_error[:3, 3] = calibration.normal(0.0, model.camera_offset, 3)
        self.camera_correction = np.eye(4)  # what the robot's own calibration puts on its believed camera pose (the
        # world sets it: ``handlebt.sim.self_calibration``); its camera is believed at the truth x error x this
        self.rng = sensor_rng(seed)
        rng = self.rng
        self.base_scale = float(1.0 + rng.normal(0.0, model.base_scale_error))  # true travel per sensed
        self.yaw_scale = float(1.0 + rng.normal(0.0, model.base_yaw_error))
        self.ft_offset = rng.normal(0.0, model.ft_bias, 6) * np.array([1, 1, 1, 0.01, 0.01, 0.01])
        self.drifting = model.base_scale_error > 0 or model.base_yaw_error > 0 or model.odometry_drift > 0

    # -- proprioception ------------------------------------------------------------------------

    def joints(self, positions: np.ndarray) -> np.ndarray:
        if self.model.joint_noise == 0:
            return positions
        return positions + self.rng.normal(0.0, self.model.joint_noise, len(positions))

    def fingers(self, positions: np.ndarray) -> np.ndarray:
        step = self.model.finger_resolution
        return positions if step == 0 else np.round(positions / step) * step

    def wrench(self, reading: np.ndarray, dt: float) -> np.ndarray:
        """A wrist reading: the truth, the sensor's offset (which wanders ``dt`` since the last read), noise."""
        m = self.model
        if m.ft_drift > 0 and dt > 0:
            self.ft_offset = self.ft_offset + self.rng.normal(0.0, m.ft_drift * np.sqrt(dt), 6) * np.array(
                [1, 1, 1, 0.01, 0.01, 0.01])
        noise = self.rng.normal(0.0, m.ft_noise, 6) * np.array([1, 1, 1, 0.01, 0.01, 0.01]) if m.ft_noise else 0.0
        return reading + self.ft_offset + noise

    @property
    def wrist_range(self) -> tuple[float, float]:
        """The wrist sensor's rated range (N on each force axis, N·m on each torque axis; infinite: it never clips)."""
        return (self.model.ft_range or np.inf, self.model.ft_torque_range or np.inf)

    def odometry_step(self, true_step: np.ndarray) -> np.ndarray:
        """What the odometry senses of a true planar step (dx, dy, dyaw in the base's frame): the base
        travels ``base_scale`` and turns ``yaw_scale`` times what its wheels report, plus random drift per
        metre moved (``travelled``)."""
        sensed = np.array([true_step[0] / self.base_scale, true_step[1] / self.base_scale,
                           true_step[2] / self.yaw_scale])
        if self.model.odometry_drift > 0:
            sensed = sensed + self.rng.normal(0.0, self.model.odometry_drift * travelled(true_step), 3)
        return sensed

    # -- the head camera -------------------------------------------------------------------------

    def colour(self, rgb: np.ndarray) -> np.ndarray:
        """The colour image as the camera delivers it: exposure and white balance off, shot and read noise."""
        m = self.model
        if m.colour_noise == 0 and m.exposure_error == 0 and m.white_balance_error == 0:
            return rgb
        gain = 2.0 ** self.rng.normal(0.0, m.exposure_error) * (1.0 + self.rng.normal(0.0, m.white_balance_error, 3))
        linear = rgb.astype(np.float32) * gain.astype(np.float32)
        if m.colour_noise > 0:  # shot noise grows with the signal's square root; σ = colour_noise at mid-grey
            sigma = m.colour_noise * np.sqrt(np.maximum(linear, 1.0) / 128.0)
            linear += self.rng.standard_normal(linear.shape, dtype=np.float32) * sigma
        return np.clip(linear + 0.5, 0, 255).astype(np.uint8)

    def depth(self, depth: np.ndarray, focal: float, far: float) -> np.ndarray:
        """The depth image as the camera delivers it (``far`` where it has no reading).

        ``focal`` is the rendered image's focal length in pixels; the shadow and the quantisation are
        worked at the camera's native one (``NATIVE_FOCAL``) and scaled.
        """
        m = self.model
        z = depth.astype(np.float32, copy=True)
        valid = z < far * 0.99
        if m.ideal:
            return z
        scale = focal / NATIVE_FOCAL  # rendered pixels per native pixel
        if m.depth_noise > 0:
            z = self._lateral(z, valid, scale)
            valid = z < far * 0.99
        theta = self._incidence(z, valid, focal) if m.grazing_limit < 90.0 or m.depth_noise > 0 else None
        if theta is not None and m.grazing_limit < 90.0:
            valid &= theta < np.radians(m.grazing_limit)
        if m.projector_baseline > 0:
            valid &= ~self._shadowed(z, valid, focal * m.projector_baseline)
        valid &= (z >= m.depth_near) & (z <= m.depth_far)
        if theta is not None and m.depth_noise > 0:
            zs = np.where(valid, z, 1.0)
            angle = np.minimum(theta, np.radians(85.0))
            sigma = (0.0012 + 0.0019 * (zs - 0.4) ** 2 + 0.0001 / np.sqrt(zs) * angle**2 / (np.pi / 2 - angle) ** 2)
            z = z + (m.depth_noise * sigma * self.rng.standard_normal(z.shape, dtype=np.float32)).astype(np.float32)
        if m.disparity_step > 0:
            fb = NATIVE_FOCAL * max(m.projector_baseline, 0.075)
            disparity = np.round(fb / np.maximum(z, 1e-3) / m.disparity_step) * m.disparity_step
            z = (fb / np.maximum(disparity, 1e-6)).astype(np.float32)
        return np.where(valid, z, np.float32(far)).astype(np.float32)

    def _lateral(self, z: np.ndarray, valid: np.ndarray, scale: float) -> np.ndarray:
        """Edges jitter by ~0.8 native pixels: near a discontinuity a pixel may read its neighbour's depth."""
        sigma = LATERAL_PX * self.model.depth_noise * scale
        height, width = z.shape
        du = np.clip(np.rint(self.rng.normal(0.0, sigma, z.shape)), -2, 2).astype(np.int32)
        dv = np.clip(np.rint(self.rng.normal(0.0, sigma, z.shape)), -2, 2).astype(np.int32)
        rows = np.clip(np.arange(height)[:, None] + dv, 0, height - 1)
        cols = np.clip(np.arange(width)[None, :] + du, 0, width - 1)
        return z[rows, cols]

    @staticmethod
    def _incidence(z: np.ndarray, valid: np.ndarray, focal: float) -> np.ndarray:
        """Angle between each pixel's ray and its surface's normal (from the depth image's gradient)."""
        dz_du = np.zeros_like(z)
        dz_dv = np.zeros_like(z)
        dz_du[:, 1:-1] = (z[:, 2:] - z[:, :-2]) / 2
        dz_dv[1:-1, :] = (z[2:, :] - z[:-2, :]) / 2
        pixel = np.maximum(z, 1e-3) / focal  # metres one pixel spans at this depth
        # the surface's slope along each image axis; across an edge (a jump) it is no surface: leave it be
        gu, gv = dz_du / pixel, dz_dv / pixel
        jump = (np.abs(dz_du) > 0.02) | (np.abs(dz_dv) > 0.02) | ~valid
        gu, gv = np.where(jump, 0.0, gu), np.where(jump, 0.0, gv)
        return np.arctan(np.hypot(gu, gv)).astype(np.float32)  # the ray ~ the optical axis (a 58° view)

    @staticmethod
    def _shadowed(z: np.ndarray, valid: np.ndarray, fb: float) -> np.ndarray:
        """Pixels the projector cannot light: a nearer pixel up to its disparity difference to the left
        (the projector sits on the camera's left, as the Xtion's does) hides them."""
        disparity = np.where(valid, fb / np.maximum(z, 1e-3), 0.0)
        shadow = np.zeros(z.shape, dtype=bool)
        for k in range(1, SHADOW_REACH + 1):
            shadow[:, k:] |= disparity[:, :-k] - disparity[:, k:] > k
        return shadow
