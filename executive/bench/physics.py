"""Benchmarks of the simulated world alone, without a tree: ``handlebt bench physics`` and ``bench sweep``.

``speed`` prints physics steps per second and the CPU time of one scripted drawer and fridge
episode; ``sweep`` prints what a grasp offset along each handle axis achieves (grasped / opened),
which shows that where the grasp is placed decides the outcome.
"""

from __future__ import annotations

import time

import numpy as np

from handlebt.executive.bench.scripted import scripted_open
from handlebt.sim.world import build_world


def speed(episodes: int) -> None:
    world = build_world({"preset": "drawer", "randomize": False}, 0)
    started = time.perf_counter()
    for _ in range(600):
        world.step()
    idle = 600 * 4 / (time.perf_counter() - started)
    world.close()
    print(f"physics steps/s (idle drawer scene): {idle:,.0f}")
    for preset in ("drawer", "fridge"):
        cpu, opened = [], []
        for seed in range(episodes):
            world = build_world({"preset": preset}, seed)
            started = time.process_time()
            result = scripted_open(world)
            cpu.append(time.process_time() - started)
            opened.append(result.opened)
            world.close()
        unit = "m" if preset == "drawer" else "deg"
        shown = np.mean(opened) if preset == "drawer" else np.degrees(np.mean(opened))
        print(f"{preset}: scripted episode CPU median {np.median(cpu):.2f} s (max {max(cpu):.2f} s), "
              f"mean opening {shown:.2f} {unit} over {episodes} seeds")


def sweep() -> None:
    axes = {"x (depth, + is shallower)": 0, "y (along the bar)": 1, "z (across the bar)": 2}
    offsets = [-0.02, -0.01, -0.005, 0.0, 0.005, 0.01, 0.02, 0.03]
    for preset in ("drawer", "fridge"):
        print(f"\n{preset}: grasp offset from the bar's centre → grasped / opened")
        for label, axis in axes.items():
            values = offsets if axis != 1 else [0.0, 0.04, 0.08, 0.10, 0.12, 0.14]
            row = []
            for value in values:
                local = np.zeros(3)
                local[axis] = value
                world = build_world({"preset": preset, "randomize": False}, 0)
                result = scripted_open(world, grasp_local=local)
                world.close()
                opened = f"{result.opened:.2f}m" if preset == "drawer" else f"{np.degrees(result.opened):.0f}°"
                row.append(f"{value * 100:+.1f}cm:{'G' if result.grasped else '-'}/{opened}")
            print(f"  {label:28s} " + "  ".join(row))
