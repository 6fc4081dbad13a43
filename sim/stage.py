"""The part of a world that stays between episodes: a physics client with the robot loaded.

Use ``acquire_stage`` when building a world and ``release_stage`` when closing it. Loading
the robot (its meshes for the camera's renderer) is most of what building a world costs, so a
process keeps each stage it released and hands it to its next world with every other body removed;
the world then loads its scene and resets the robot's joints and commands. What a reused stage still
holds of its past must not reach the next episode:

- Each world lays its own ground. Bullet keeps a contact manifold, with the impulses it warm-starts
  the solver from, for as long as both bodies stay, and the robot's chassis rests on the ground.
- Bullet's broadphase keeps its pairs, and the solver its contacts, in the order the last episodes'
  motions left; the stage asks Bullet to sort them (``deterministicOverlappingPairs``), so that they
  come in one order whatever ran before.
- The bodies are removed last first, so that the next world's bodies get the ids they get on a new
  stage (robot, ground, then the scene).

One thing is not reset: PyBullet's TinyRenderer alternates, render by render on a client, between two
images that can differ in an odd pixel by one level (measured on arm links in some postures; none in
twenty stowed looks, four of each preset; renders two apart are equal), so a look's image could depend on
how many renders the stage made before it.

A reused stage then runs an episode bit for bit as a new one does: tests/test_sim_world.py compares,
joint by joint at every step, a scripted fridge episode after a lever door and a drawer, and a lever-door
tree episode after eight episodes of other trees and faults, with the same episodes on a new stage.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, replace

from handlebt.sim.bullet import connect, p
from handlebt.sim.floor import CheckerFloor
from handlebt.sim.robot_model import robot_urdf_path

PHYSICS_HZ = 240
SOLVER_ITERATIONS = 40
"""The most sequential-impulse iterations a physics step may take. Bullet stops earlier once the solution
settles, as it does in free motion; steps whose contacts do not settle (fingers on a handle, in some scenes)
run to the cap, and there 40 costs half of 80. Chosen on validation scenes against the first version's 80:
reaches through free space end where they did to the micrometre, the scripted grasps and the grasp-offset
sweep come out as before, the shipped models opened every one of 60 scenes in both, and those episodes took
~15 % less CPU (docs: results, "Speed")."""
STAGE_WORLDS = 50
"""How many worlds a stage serves before it is disconnected and a new one made. PyBullet frees what a removed body
held in its renderer and its shape tables only when the client goes (bullet3 issues 2086 and 3285): each world
would leave ~70 kB behind, 70 MB over a thousand episodes (``handlebt bench soak``). A new stage costs one
robot load (~0.3 s) per this many episodes, and runs each episode as a reused one does (see above)."""
WRIST_SENSOR_JOINT = "panda_hand_joint"  # the joint whose reaction force is the wrist's force-torque reading


@dataclass
class Stage:
    """A physics client holding the robot and, once acquired, a new ground plane and nothing else."""

    client: int
    robot: int  # the robot's body
    gui: bool
    ground_shape: int  # the plane's collision shape, made once per client
    ground: int = -1  # this world's ground body (see ``clear``)
    worlds: int = 0  # how many worlds have used it
    floor: CheckerFloor | None = None  # the ground as the camera draws it (its colours probed once per client)

    def clear(self) -> None:
        """Remove every body but the robot (the last world's scene and ground, and with them every contact
        the robot had), then lay a new ground. The bodies go last first, so that PyBullet, which hands
        out the ids it freed last first, gives the next world's bodies the ids they have on a new stage."""
        bodies = [p.getBodyUniqueId(i, physicsClientId=self.client)
                  for i in range(p.getNumBodies(physicsClientId=self.client))]
        for body in sorted(bodies, reverse=True):
            if body != self.robot:
                p.removeBody(body, physicsClientId=self.client)
        self.ground = p.createMultiBody(0, self.ground_shape, physicsClientId=self.client)
        if self.floor is not None:
            self.floor = replace(self.floor, body=self.ground)


_idle: dict[int, list[Stage]] = {}  # per process (a forked child cannot use its parent's clients)


def _new_stage(gui: bool) -> Stage:
    client = connect(gui)
    p.resetSimulation(physicsClientId=client)
    p.setGravity(0, 0, -9.81, physicsClientId=client)
    p.setTimeStep(1 / PHYSICS_HZ, physicsClientId=client)
    p.setPhysicsEngineParameter(numSolverIterations=SOLVER_ITERATIONS, deterministicOverlappingPairs=1,
                                physicsClientId=client)
    robot = p.loadURDF(robot_urdf_path(), useFixedBase=True, physicsClientId=client,
                       flags=p.URDF_USE_INERTIA_FROM_FILE)
    for j in range(p.getNumJoints(robot, physicsClientId=client)):
        if p.getJointInfo(robot, j, physicsClientId=client)[1].decode() == WRIST_SENSOR_JOINT:
            p.enableJointForceTorqueSensor(robot, j, True, physicsClientId=client)
    stage = Stage(client, robot, gui, p.createCollisionShape(p.GEOM_PLANE, physicsClientId=client))
    stage.clear()
    stage.floor = CheckerFloor.probe(client, stage.ground)  # two renders: the renderer's alternation keeps its phase
    return stage


def acquire_stage(gui: bool = False) -> Stage:
    """A stage for a new world: one this process released, cleared of its scene, else a new one (a GUI
    stage is always new: its window belongs to one world)."""
    idle = _idle.get(os.getpid(), [])
    while idle and not gui:
        stage = idle.pop()
        if p.isConnected(stage.client):
            stage.clear()
            return stage
    return _new_stage(gui)


def release_stage(stage: Stage) -> None:
    """Keep a closed world's stage for this process's next world (a GUI stage is disconnected, and so is one that
    has served ``STAGE_WORLDS`` worlds)."""
    if not p.isConnected(stage.client):
        return
    stage.worlds += 1
    if stage.gui or stage.worlds >= STAGE_WORLDS:
        p.disconnect(stage.client)
    else:
        _idle.setdefault(os.getpid(), []).append(stage)
