"""The frames of ``RoleAllocationEnv(render_mode="rgb_array")``: a plain
picture of the installation (matplotlib, off screen), not the Meshcat
scene: the allowed region, the target, the panel point, alpha_1 and the
operator's force."""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from roledrake.task import TaskGeometry

# Frame size (pixels) and resolution.
WIDTH, HEIGHT, DPI = 480, 240, 80


def render_frame(geometry: TaskGeometry, position: np.ndarray,
                 alpha: float, force: float, time: float) -> np.ndarray:
    """One RGB frame (HEIGHT x WIDTH x 3, uint8): the task seen from
    above (x, y; along x for the 1-DOF model) with the panel point at
    ``position`` (m), beside a bar of alpha_1; the title gives ``time``
    (s) and |f_h| ``force`` (N)."""
    figure = Figure(figsize=(WIDTH / DPI, HEIGHT / DPI), dpi=DPI)
    canvas = FigureCanvasAgg(figure)
    scene, bar = figure.subplots(1, 2, width_ratios=(6, 1))
    flat = geometry.dim == 1

    def xy(point):
        point = np.asarray(point, float)
        return (point[0], 0.0) if flat else (point[0], point[1])

    (x0, y0), (x1, y1) = xy(geometry.low_min), xy(geometry.low_max)
    scene.fill_between([x0, x1], [y0 - 0.05] * 2 if flat else [y0] * 2,
                       [y1 + 0.05] * 2 if flat else [y1] * 2,
                       color="0.88", label="allowed region")
    entrance, target = xy(geometry.entrance), xy(geometry.target)
    scene.plot(*zip(entrance, target), color="0.5", lw=6,
               solid_capstyle="butt", label="opening")
    scene.plot(*target, "kx", ms=9, label="target")
    scene.plot(*xy(position), "o", color="tab:green", ms=8, label="panel")
    if flat:
        scene.set_yticks([])
    else:
        scene.set_ylabel("y (m)")
    scene.set_xlabel("x (m)")
    scene.legend(fontsize=6, loc="best")
    scene.set_title(f"t = {time:.2f} s, |f_h| = {force:.1f} N",
                    fontsize=8)
    bar.bar([0], [alpha], color="tab:green")
    bar.set_ylim(0.0, 1.0)
    bar.set_xticks([])
    bar.set_title("alpha_1", fontsize=8)
    figure.tight_layout()
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()
