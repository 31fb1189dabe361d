"""Visual-only scenery of the stations: the floor, the panel's glass and
rim, the curtain-wall frame round the opening. Colours are RGBA."""

from __future__ import annotations

from typing import Sequence

import numpy as np
from pydrake.geometry import Box
from pydrake.math import RigidTransform
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import RigidBody

# Colours (RGBA); the recording's legend names GLASS and FRAME.
GLASS = np.array([0.45, 0.68, 0.90, 0.35])
_ALUMINIUM = np.array([0.70, 0.72, 0.75, 1.0])
FRAME = np.array([0.42, 0.44, 0.47, 1.0])
_SEAL = np.array([0.10, 0.10, 0.10, 1.0])
_FLOOR = np.array([0.78, 0.78, 0.76, 1.0])
_RAIL = np.array([0.30, 0.30, 0.32, 1.0])


def _add_floor(plant: MultibodyPlant, size: float = 8.0) -> None:
    plant.RegisterVisualGeometry(
        plant.world_body(), RigidTransform([0.0, 0.0, -0.01]),
        Box(size, size, 0.02), "floor", _FLOOR)


def _add_panel_visuals(plant: MultibodyPlant, body: RigidBody,
                       size: Sequence[float], X_BC: RigidTransform) -> None:
    """Semi-transparent glass box of ``size`` centred at C, with the
    aluminium edge frame of a unitized panel."""
    thickness, width, height = size
    plant.RegisterVisualGeometry(body, X_BC, Box(thickness, width, height),
                                 "panel_glass", GLASS)
    rim = min(0.06, 0.1 * min(width, height))
    proud = thickness + 0.004
    for name, y, z, w, h in (
            ("panel_rim_left", -(width - rim) / 2, 0.0, rim, height),
            ("panel_rim_right", (width - rim) / 2, 0.0, rim, height),
            ("panel_rim_bottom", 0.0, -(height - rim) / 2, width, rim),
            ("panel_rim_top", 0.0, (height - rim) / 2, width, rim)):
        plant.RegisterVisualGeometry(
            body, X_BC @ RigidTransform([0.0, y, z]), Box(proud, w, h),
            name, _ALUMINIUM)


def _add_curtain_wall_frame(plant: MultibodyPlant, entrance: np.ndarray,
                            target: np.ndarray, panel_size: Sequence[float],
                            clearance: float, overshoot: float) -> None:
    """Visual-only curtain-wall frame, welded to the world, round the opening.

    The opening is the panel's width x height plus ``clearance`` on each
    side, centred on the entrance -> target axis (world +x). Mullions and
    transoms run in depth from the entrance plane (where P, on the panel's
    front face, enters) to ``overshoot`` past the target, where a back stop
    closes the opening.
    """
    world = plant.world_body()
    _, width, height = panel_size
    x0, x1 = entrance[0], target[0] + overshoot
    depth, xc = x1 - x0, 0.5 * (entrance[0] + target[0] + overshoot)
    yc, zc = entrance[1], entrance[2]
    half_w, half_h = width / 2 + clearance, height / 2 + clearance
    member = 0.08  # face width of mullions and transoms (m)
    top = zc + half_h + member + 0.6  # mullions run from the floor to here
    for side, sign in (("left", -1.0), ("right", 1.0)):
        plant.RegisterVisualGeometry(
            world, RigidTransform([xc, yc + sign * (half_w + member / 2),
                                   top / 2]),
            Box(depth, member, top), f"wall_mullion_{side}", FRAME)
    for side, sign in (("bottom", -1.0), ("top", 1.0)):
        plant.RegisterVisualGeometry(
            world, RigidTransform([xc, yc, zc + sign * (half_h + member / 2)]),
            Box(depth, 2 * half_w, member), f"wall_transom_{side}", FRAME)
    lip, lip_thickness = 0.035, 0.02  # back stop (m)
    xs = x1 + lip_thickness / 2
    for name, y, z, w, h in (
            ("left", yc - half_w + lip / 2, zc, lip, 2 * half_h),
            ("right", yc + half_w - lip / 2, zc, lip, 2 * half_h),
            ("bottom", yc, zc - half_h + lip / 2, 2 * half_w, lip),
            ("top", yc, zc + half_h - lip / 2, 2 * half_w, lip)):
        plant.RegisterVisualGeometry(
            world, RigidTransform([xs, y, z]), Box(lip_thickness, w, h),
            f"wall_back_stop_{name}", _SEAL)
