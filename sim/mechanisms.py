"""What makes a door or drawer resist as a kitchen's do: friction, a gasket's or catch's hold when shut, a
soft-close pull over the last of its travel, a closer's spring, damping.

Build a ``Mechanism`` for each joint a scene's parts move on (``handlebt.sim.scenes.build_scene`` does), call
``start`` once and ``apply`` before every physics step (``SimWorld.step`` does): the joint's motor holds it
with its static friction (and, while shut, the gasket's break-away force), and its springs and damping act
as a joint torque (PyBullet applies a torque command for one step only, hence every step). Nothing is
scripted: the robot's pull moves the joint only once it overcomes what holds it. The parameters are
declared with the scenes (``handlebt.sim.scene_config``); typical figures: a fridge's magnetic gasket lets go
at 15–40 N at the handle, a soft-close drawer draws itself in over its last 2–5 cm with up to 14 N, a
cabinet's magnetic catch holds with a few newtons.
"""

from __future__ import annotations

from dataclasses import dataclass

from handlebt.sim.bullet import p


@dataclass(frozen=True)
class Mechanism:
    """One joint's resistance (forces in N and N·s/m for a drawer, torques in N·m and N·m·s/rad for a door).

    ``friction`` holds it anywhere; ``breakaway`` holds it more while it is within ``catch`` of shut (a
    gasket's magnet, a catch); ``closing`` draws it shut within ``closing_range`` of shut, fading to nothing
    at that edge (a soft-close, the gasket's pull); ``spring`` draws it shut everywhere (a closer, a lever's
    preloaded return spring), ``stiffness`` more the farther it is open; ``damping`` resists its speed.
    """

    body: int
    joint: int
    friction: float
    breakaway: float = 0.0
    catch: float = 0.0
    closing: float = 0.0
    closing_range: float = 0.0
    spring: float = 0.0
    stiffness: float = 0.0
    damping: float = 0.0

    @property
    def passive(self) -> bool:
        """Whether only friction acts (set once, nothing to apply per step)."""
        return not (self.breakaway or self.closing or self.spring or self.stiffness or self.damping)

    def hold(self, opening: float) -> float:
        """The most the joint's motor resists with at this opening (static friction, and the catch's hold)."""
        return self.friction + (self.breakaway if opening < self.catch else 0.0)

    def drive(self, opening: float, speed: float) -> float:
        """The joint force or torque its springs and damping apply (positive opens)."""
        pull = 0.0
        if self.closing > 0 and opening < self.closing_range:
            pull -= self.closing * (1.0 - max(opening, 0.0) / self.closing_range)
        pull -= self.spring + self.stiffness * max(opening, 0.0)
        return pull - self.damping * speed

    def start(self, client: int) -> None:
        """Make the joint passive, held by its friction (URDF joints start motor-locked)."""
        p.setJointMotorControl2(self.body, self.joint, p.VELOCITY_CONTROL, targetVelocity=0.0,
                                force=self.hold(0.0), physicsClientId=client)
        p.changeDynamics(self.body, self.joint, jointDamping=0.0, linearDamping=0.0, angularDamping=0.0,
                         physicsClientId=client)

    def apply(self, client: int) -> None:
        """Before a physics step: the motor's hold for where the joint is now, and its springs' torque."""
        if self.passive:
            return
        opening, speed = p.getJointState(self.body, self.joint, physicsClientId=client)[:2]
        if self.breakaway > 0:
            p.setJointMotorControl2(self.body, self.joint, p.VELOCITY_CONTROL, targetVelocity=0.0,
                                    force=self.hold(opening), physicsClientId=client)
        torque = self.drive(opening, speed)
        if torque != 0.0:
            p.setJointMotorControl2(self.body, self.joint, p.TORQUE_CONTROL, force=torque, physicsClientId=client)
