"""URDF text for the scenes' parts: boxes, inertias, bar handles on posts, materials.

Use these when writing a scene's URDF (``handlebt.sim.scenes``, ``handlebt.sim.doors``): each returns a
fragment of URDF XML in metres, so every scene writes its geometry the same way.
"""

from __future__ import annotations

import numpy as np

PANEL = 0.02  # m: thickness of drawer fronts and doors


def rgba(color: tuple[float, float, float]) -> str:
    return f"{color[0]:.3f} {color[1]:.3f} {color[2]:.3f} 1"


def box(xyz, size, material: str, collide: bool = True) -> str:
    geometry = f'<geometry><box size="{size[0]:.4f} {size[1]:.4f} {size[2]:.4f}"/></geometry>'
    origin = f'<origin xyz="{xyz[0]:.4f} {xyz[1]:.4f} {xyz[2]:.4f}"/>'
    out = f'<visual>{origin}{geometry}<material name="{material}"/></visual>'
    if collide:
        out += f"<collision>{origin}{geometry}</collision>"
    return out


def inertial(mass: float) -> str:
    return (f'<inertial><mass value="{mass}"/><inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" '
            f'izz="0.05"/></inertial>')


def bar_link(name: str, length: float, radius: float) -> str:
    geometry = f'<geometry><cylinder radius="{radius:.4f}" length="{length:.4f}"/></geometry>'
    origin = f'<origin rpy="{np.pi / 2:.6f} 0 0"/>'
    return (f'<link name="{name}">{inertial(0.2)}<visual>{origin}{geometry}<material name="handle"/></visual>'
            f"<collision>{origin}{geometry}</collision></link>")


def standoffs(face_x: float, y_centre: float, z_centre: float, length: float, standoff: float,
               along: str) -> str:
    """Two posts from the panel face (at ``face_x``, panel frame) out to the bar."""
    out = ""
    for sign in (-1, 1):
        if along == "y":
            xyz = (face_x - standoff / 2, y_centre + sign * (length / 2 - 0.012), z_centre)
        else:
            xyz = (face_x - standoff / 2, y_centre, z_centre + sign * (length / 2 - 0.012))
        out += box(xyz, (standoff, 0.012, 0.012), "handle", collide=False)
    return out


def materials(cfg) -> str:
    return (f'<material name="panel"><color rgba="{rgba(cfg.panel_color)}"/></material>'
            f'<material name="handle"><color rgba="{rgba(cfg.handle_color)}"/></material>'
            '<material name="dark"><color rgba="0.2 0.2 0.2 1"/></material>')
