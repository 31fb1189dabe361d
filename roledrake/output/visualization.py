"""Headless Meshcat: the scene, the operator, the human force, alpha_1,
and the recording of an episode.

Meshcat is bound to localhost on a free port (never all interfaces). An
episode recorded with :meth:`RunVisualizer.start_recording` becomes a
self-contained HTML file with
:func:`roledrake.output.recording.save_recording`;
:data:`LEGEND` names the colours drawn here.
"""

from __future__ import annotations

import logging

import numpy as np
from pydrake.geometry import (Box, Cylinder, Meshcat, MeshcatAnimation,
                              MeshcatCone, MeshcatParams, MeshcatVisualizer,
                              MeshcatVisualizerParams, Rgba, Sphere)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.systems.framework import DiagramBuilder, LeafSystem

from roledrake.config import Scenario
from roledrake.station import Station
from roledrake.station.scenery import FRAME, GLASS
from roledrake.task import TaskGeometry

# The force arrow starts at the operator's hands and points the way they
# push: ARROW_SCALE (m per N) times |f_h|, kept within [ARROW_MIN,
# ARROW_MAX] (m) and ARROW_FLOOR (m) clear of the floor, with a head of
# ARROW_HEAD (m); drawn over everything else, hidden below ARROW_HIDDEN (N).
ARROW_SCALE = 0.02
ARROW_MIN = 0.25
ARROW_MAX = 0.8
ARROW_FLOOR = 0.05
ARROW_HEAD = 0.1
ARROW_HIDDEN = 0.5
ROOT = "/roledrake"
# One colour per meaning: each agent's share of the alpha_1 bar has that
# agent's colour (the operator's green, the arm's orange of
# roledrake_arm.urdf); the allowed regions of P are a neutral translucent.
HUMAN_COLOUR = Rgba(0.1, 0.6, 0.3, 1.0)
ROBOT_COLOUR = Rgba(0.96, 0.47, 0.05, 1.0)
FORCE_COLOUR = Rgba(0.85, 0.1, 0.65, 1.0)
ALLOWED_COLOUR = Rgba(0.6, 0.6, 0.66, 0.18)
MARKER_COLOUR = Rgba(0.1, 0.1, 0.12, 1.0)
# The alpha_1 bar rides beside the panel's -y edge, at this offset from P
# (m, world axes; in the camera's view to the right of the panel and the
# operator, clear of the arm and the frame), ALPHA_BAR_HEIGHT (m) tall and
# ALPHA_BAR_WIDTH (m) square.
ALPHA_BAR_OFFSET = np.array([0.3, -0.9, -0.4])
ALPHA_BAR_HEIGHT = 1.0
ALPHA_BAR_WIDTH = 0.15
# The recording's legend, one line per colour: (colour, mark, label).
LEGEND = (
    (HUMAN_COLOUR, "\u25a0",
     "operator, and the human share \u03b1\u2081 (the bar's lower part)"),
    (ROBOT_COLOUR, "\u25a0",
     "robot arm, and the robot share 1 \u2212 \u03b1\u2081 (the bar's upper "
     "part)"),
    (FORCE_COLOUR, "\u27a4",
     f"human force f_h, from the hands: {ARROW_SCALE:g} m per N, at least "
     f"{ARROW_MIN:g} m, at most {ARROW_MAX:g} m; none below "
     f"{ARROW_HIDDEN:g} N"),
    (ALLOWED_COLOUR, "\u25a0",
     "allowed region of the panel's point P: transport area, opening "
     "corridor"),
    (MARKER_COLOUR, "\u25cf", "start and target of P"),
    (Rgba(*GLASS), "\u25a0", "panel"),
    (Rgba(*FRAME), "\u25a0", "curtain-wall frame"),
)
# Replays of the recorded animation (Meshcat wants a count, not a flag):
# hours of an installation of a few seconds.
REPLAYS = 10000
HANDLE_BELOW_P = 0.35
HANDLE_SPREAD = 0.12
FOREARM = 0.3  # m


def start_meshcat(verbose: bool = False) -> Meshcat:
    """A Meshcat server on localhost only, on a free port; Drake's
    "Meshcat listening ..." line is logged only when ``verbose``."""
    logger = logging.getLogger("drake")
    level = logger.level
    if not verbose:
        logger.setLevel(max(level, logging.WARNING))
    try:
        return Meshcat(MeshcatParams(host="localhost", port=0))
    finally:
        logger.setLevel(level)


def _task_frame(station: Station):
    """(axes, offset): world point = axes @ task point + offset.

    On the arm task coordinates are world coordinates; the 1-DOF axis is
    world x at P's start height and lateral position.
    """
    axes = station.task_axes
    offset = np.zeros(3)
    if station.dim == 1:
        offset = station.X_WP_start.translation() * [0.0, 1.0, 1.0]
    return axes, offset


def _world_points(station: Station, *points):
    """Task points as 3-D world points."""
    axes, offset = _task_frame(station)
    return [axes @ np.asarray(p, float) + offset for p in points]


def draw_task(meshcat: Meshcat, station: Station,
              geometry: TaskGeometry) -> None:
    """Draws the allowed regions of P (the low-restricted area and the
    opening's corridor), its start and its target."""
    low_min, low_max = _world_points(station, geometry.low_min,
                                     geometry.low_max)
    if station.dim == 1:
        low_min, low_max = low_min - [0, 0.4, 0.4], low_max + [0, 0.4, 0.4]
    size = low_max - low_min
    meshcat.SetObject(f"{ROOT}/low_area", Box(*size), ALLOWED_COLOUR)
    meshcat.SetTransform(f"{ROOT}/low_area",
                         RigidTransform((low_min + low_max) / 2))
    entrance, target, start = _world_points(
        station, geometry.entrance, geometry.target, geometry.start)
    axis = (target - entrance) / np.linalg.norm(target - entrance)
    length = geometry.corridor_end
    width = 2 * geometry.half_width
    meshcat.SetObject(f"{ROOT}/opening", Box(length, width, width),
                      ALLOWED_COLOUR)
    rotation = RotationMatrix.MakeFromOneVector(axis, 0)
    meshcat.SetTransform(f"{ROOT}/opening", RigidTransform(
        rotation, entrance + axis * length / 2))
    for name, point in (("start", start), ("target", target)):
        meshcat.SetObject(f"{ROOT}/{name}", Sphere(0.03), MARKER_COLOUR)
        meshcat.SetTransform(f"{ROOT}/{name}", RigidTransform(point))


def _cylinder_between(meshcat: Meshcat, path: str, a, b, radius: float,
                      colour: Rgba) -> None:
    """A fixed cylinder of ``radius`` (m) from point ``a`` to ``b``."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    length = float(np.linalg.norm(b - a))
    meshcat.SetObject(path, Cylinder(radius, length), colour)
    meshcat.SetTransform(path, RigidTransform(
        RotationMatrix.MakeFromOneVector((b - a) / length, 2), (a + b) / 2))


def draw_operator(meshcat: Meshcat, path: str, handle_height: float,
                  behind: np.ndarray, colour: Rgba = HUMAN_COLOUR) -> None:
    """A simple operator in the frame of its handle (the point between the
    hands, at the origin; z up): hands, forearms and upper arms, a torso,
    a head and legs down to the floor ``handle_height`` (m) below.
    ``behind`` is the horizontal unit vector from the hands to the body."""
    behind = np.asarray(behind, float)
    side = np.cross([0.0, 0.0, 1.0], behind)
    floor = -handle_height
    shoulder_height = 0.35
    body = behind * (FOREARM + 0.2)
    for sign, name in ((1, "left"), (-1, "right")):
        hand = sign * HANDLE_SPREAD * side
        elbow = hand + behind * FOREARM - [0, 0, 0.05]
        shoulder = body + sign * 0.2 * side + [0, 0, shoulder_height]
        meshcat.SetObject(f"{path}/{name}_hand", Sphere(0.05), colour)
        meshcat.SetTransform(f"{path}/{name}_hand", RigidTransform(hand))
        _cylinder_between(meshcat, f"{path}/{name}_forearm", hand, elbow,
                          0.035, colour)
        _cylinder_between(meshcat, f"{path}/{name}_upper_arm", elbow,
                          shoulder, 0.04, colour)
        hip = body + sign * 0.1 * side + [0, 0, shoulder_height - 0.6]
        _cylinder_between(meshcat, f"{path}/{name}_leg", hip,
                          [hip[0], hip[1], floor], 0.06, colour)
    meshcat.SetObject(f"{path}/torso", Box(0.22, 0.4, 0.6), colour)
    meshcat.SetTransform(f"{path}/torso", RigidTransform(
        RotationMatrix.MakeFromOneVector(behind, 0),
        body + [0, 0, shoulder_height - 0.3]))
    meshcat.SetObject(f"{path}/head", Sphere(0.12), colour)
    meshcat.SetTransform(f"{path}/head", RigidTransform(
        body + [0, 0, shoulder_height + 0.2]))


def arrow_length(f, tail_height: float) -> float:
    """The force arrow's length (m) for the force ``f`` (3, N) drawn from a
    tail ``tail_height`` (m) above the floor: ARROW_SCALE |f|, within
    [ARROW_MIN, ARROW_MAX], and shorter if need be (down to its head) to
    keep its tip ARROW_FLOOR clear of the floor."""
    magnitude = float(np.linalg.norm(f))
    longest = ARROW_MAX
    if f[2] < 0.0:
        longest = min(longest, (tail_height - ARROW_FLOOR) * magnitude
                      / -float(f[2]))
    return min(max(ARROW_SCALE * magnitude, ARROW_MIN),
               max(longest, ARROW_HEAD))


class RoleVisualizer(LeafSystem):
    """Draws the operator at the panel's handle, the human force as an
    arrow from the handle, and alpha_1 as a bar beside the panel.

    The bar stacks the human's share alpha_1 (the operator's green) under
    the robot's 1 - alpha_1 (the arm's orange); the force has a colour of
    its own (magenta), and its arrow the length :func:`arrow_length`.
    While recording, each publish is kept in :attr:`samples` (time s,
    alpha_1, |f_h| N) for the HTML overlay.

    Input ports:
        f_h: human force (n) N.
        alpha: alpha_1 (1).
        panel_state: [p (n) m, v (n) m/s].
    """

    def __init__(self, meshcat: Meshcat, station: Station,
                 publish_period: float):
        super().__init__()
        self._meshcat = meshcat
        dim = station.dim
        self._dim = dim
        self._axes, self._offset = _task_frame(station)
        self._f_h = self.DeclareVectorInputPort("f_h", dim)
        self._alpha = self.DeclareVectorInputPort("alpha", 1)
        self._panel = self.DeclareVectorInputPort("panel_state", 2 * dim)
        self._recording = False
        self._live = False
        self.samples = []
        # The handle: at the back face's -y edge, below P.
        self._p_PH = np.array([-0.1, -0.55, -HANDLE_BELOW_P])
        handle_height = (station.X_WP_start.translation()[2]
                         - HANDLE_BELOW_P)
        draw_operator(meshcat, f"{ROOT}/human", handle_height,
                      behind=np.array([-1.0, -1.0, 0.0]) / np.sqrt(2))
        # The arrow's frame: at the handle, z along f_h. Shaft: a unit
        # cylinder on z in [0, 1], scaled to the length; head: a cone
        # whose apex is the frame "tip".
        meshcat.SetObject(f"{ROOT}/force/shaft/unit", Cylinder(0.025, 1.0),
                          FORCE_COLOUR)
        meshcat.SetTransform(f"{ROOT}/force/shaft/unit",
                             RigidTransform([0, 0, 0.5]))
        meshcat.SetObject(f"{ROOT}/force/tip/head",
                          MeshcatCone(ARROW_HEAD, 0.06, 0.06), FORCE_COLOUR)
        meshcat.SetTransform(f"{ROOT}/force/tip/head", RigidTransform(
            RotationMatrix.MakeXRotation(np.pi), [0, 0, 0]))
        # Drawn over everything, so the panel, the frame or the operator
        # never hide it.
        for part in ("shaft/unit", "tip/head"):
            mesh = f"{ROOT}/force/{part}/<object>"
            meshcat.SetProperty(mesh, "material.depthTest", False)
            meshcat.SetProperty(mesh, "renderOrder", 10.0)
        width = ALPHA_BAR_WIDTH
        for name, colour in (("human", HUMAN_COLOUR), ("robot", ROBOT_COLOUR)):
            path = f"{ROOT}/alpha/{name}/box"
            meshcat.SetObject(path, Box(width, width, 1.0), colour)
            meshcat.SetTransform(path, RigidTransform([0, 0, 0.5]))
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._publish)

    def set_recording(self, recording: bool, live: bool = False) -> None:
        """Whether publishes also go into the Meshcat animation (starting
        a recording clears :attr:`samples`); ``live``: while recording,
        also draw in the live scene (``roledrake live``)."""
        if recording and not self._recording:
            self.samples = []
        self._recording = recording
        self._live = live

    def _publish(self, context):
        if self._recording and self._live:
            self._draw(context, None)
        self._draw(context, context.get_time() if self._recording else None)
        if self._recording:
            self.samples.append(self._last)

    def _draw(self, context, time):
        f = self._axes @ self._f_h.Eval(context)
        p = self._axes @ self._panel.Eval(context)[:self._dim] + self._offset
        handle = p + self._p_PH
        magnitude = float(np.linalg.norm(f))
        rotation = (RotationMatrix.MakeFromOneVector(f / magnitude, 2)
                    if magnitude > 1e-6 else RotationMatrix())
        length = arrow_length(f, handle[2])
        meshcat = self._meshcat
        meshcat.SetTransform(f"{ROOT}/human", RigidTransform(handle), time)
        meshcat.SetTransform(f"{ROOT}/force",
                             RigidTransform(rotation, handle), time)
        meshcat.SetProperty(f"{ROOT}/force", "visible",
                            magnitude > ARROW_HIDDEN, time)
        meshcat.SetProperty(f"{ROOT}/force/shaft", "scale",
                            [1.0, 1.0, length - ARROW_HEAD], time)
        meshcat.SetTransform(f"{ROOT}/force/tip",
                             RigidTransform([0, 0, length]), time)
        alpha = float(self._alpha.Eval(context)[0])
        human = max(alpha, 1e-3) * ALPHA_BAR_HEIGHT
        robot = max(1.0 - alpha, 1e-3) * ALPHA_BAR_HEIGHT
        meshcat.SetTransform(f"{ROOT}/alpha",
                             RigidTransform(p + ALPHA_BAR_OFFSET), time)
        meshcat.SetProperty(f"{ROOT}/alpha/human", "scale", [1, 1, human],
                            time)
        meshcat.SetTransform(f"{ROOT}/alpha/robot",
                             RigidTransform([0, 0, human]), time)
        meshcat.SetProperty(f"{ROOT}/alpha/robot", "scale", [1, 1, robot],
                            time)
        self._last = (context.get_time(), alpha, magnitude)


class RunVisualizer:
    """The Meshcat parts of one diagram, with recording control."""

    def __init__(self, meshcat: Meshcat, scene: MeshcatVisualizer,
                 roles: RoleVisualizer):
        self.meshcat = meshcat
        self.scene = scene
        self.roles = roles

    def start_recording(self, live: bool = False) -> None:
        """Starts a fresh animation (an earlier one is discarded), which
        replays in a loop; ``live``: the live scene moves too (a person
        is watching)."""
        self.scene.DeleteRecording()
        animation = self.scene.StartRecording(
            set_transforms_while_recording=live)
        # Replayed in a loop: a single play is over before anyone looks.
        animation.set_loop_mode(MeshcatAnimation.LoopMode.kLoopRepeat)
        animation.set_repetitions(REPLAYS)
        self.roles.set_recording(True, live)

    def stop_recording(self) -> None:
        """Stops and publishes the animation, so it is in the HTML."""
        self.roles.set_recording(False)
        self.scene.StopRecording()
        self.scene.PublishRecording()


def add_visualization(builder: DiagramBuilder, scenario: Scenario,
                      station: Station, geometry: TaskGeometry,
                      meshcat: Meshcat, f_h_port, alpha_port
                      ) -> RunVisualizer:
    """Adds the scene visualizer and the role/force visualizer."""
    period = 1.0 / scenario.visualization.frames_per_second
    scene = MeshcatVisualizer.AddToBuilder(
        builder, station.scene_graph, meshcat,
        MeshcatVisualizerParams(publish_period=period))
    draw_task(meshcat, station, geometry)
    roles = builder.AddNamedSystem("role_visualizer", RoleVisualizer(
        meshcat, station, period))
    builder.Connect(f_h_port, roles.GetInputPort("f_h"))
    builder.Connect(alpha_port, roles.GetInputPort("alpha"))
    builder.Connect(station.panel_state_output,
                    roles.GetInputPort("panel_state"))
    start, target = _world_points(station, geometry.start,
                                  geometry.target)
    # From above, behind the operator's side: the panel's path and the
    # insertion into the opening (the old diagonal view had a mullion in
    # the way).
    focus = (start + 2 * target) / 3
    meshcat.SetCameraPose(focus + [-1.3, -2.3, 2.4], focus)
    return RunVisualizer(meshcat, scene, roles)
