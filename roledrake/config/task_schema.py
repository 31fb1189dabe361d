"""The ``task`` section of a scenario: the 1-DOF model and the arm."""

import dataclasses
import math
from typing import List

from roledrake.config.base import ARM_MODEL_URL, Choice, _list

@dataclasses.dataclass
class TaskConfig:
    """Geometry and limits shared by both installation tasks.

    Points are in the world frame (m). The panel reference point (the paper's
    laser point) moves from ``start`` through the low-restricted area to the
    ``entrance`` of the frame opening, then along the opening's axis into the
    high-restricted area to ``target``. The robot is told none of this; the
    simulated operator and the metrics are.
    """

    start: List[float] = _list(0.0)
    entrance: List[float] = _list(1.2)
    target: List[float] = _list(1.5)
    # Half-width (m) of the narrow opening, measured across its axis.
    opening_half_width: float = 0.03
    # How far (m) past the target the opening extends before its back stop.
    overshoot_allowance: float = 0.02
    # Axis-aligned box (m) of the low-restricted area.
    low_area_min: List[float] = _list(-0.3)
    low_area_max: List[float] = _list(1.2)
    # The panel has arrived when the reference point is this close (m).
    target_tolerance: float = 0.01
    # The installation ends once the panel has stayed that close for this
    # long (s), so an overshoot past the target shows; 0 ends it on
    # arrival (the paper's reading). 0.5 s: the target hold of
    # center-out reaching studies (e.g. Gordon, Ghilardi & Ghez 1994).
    settle_time: float = 0.5
    # ... or this long (s) after its first arrival if it has not settled
    # by then (its settling time is then missing).
    max_dwell: float = 2.0
    # An episode that has not reached the target by then is cut off (s).
    time_limit: float = 30.0
    # Mass of the curtain-wall panel (kg).
    panel_mass: float = 100.0
    # Joint-space tracking gains of the inverse-dynamics controller
    # (1/s^2 and 1/s: they multiply the joint error before the mass matrix).
    tracking_kp: float = 900.0
    tracking_kd: float = 60.0

    @property
    def dim(self) -> int:
        """Number of translational axes the panel moves along."""
        return len(self.start)


@dataclasses.dataclass
class OneDofTaskConfig(TaskConfig):
    """The paper's 1-DOF model (Eq. 1): the panel slides on one axis.

    Positions are arc length along the arm task's path, so the two tasks share
    distances, speeds and fuzzy ranges.
    """


class ArmIkMethod(Choice):
    """``task.ik``: how the arm station turns the desired panel motion into
    joint targets."""

    # The QP integrator, with joint velocity limits.
    DIFFERENTIAL = "differential"
    # The arm's closed form: about twice as fast per tick, no velocity
    # limits.
    ANALYTIC = "analytic"


# The strings ``task.ik`` accepts, for checks of a plain ``ik`` argument.
ARM_IK_METHODS = ArmIkMethod.values()


@dataclasses.dataclass
class ArmTaskConfig(TaskConfig):
    """The panel carried by roledrake's 6-DOF arm in a curtain-wall frame."""

    start: List[float] = _list(1.45, -0.95, 1.2)
    entrance: List[float] = _list(1.45, 0.25, 1.2)
    target: List[float] = _list(1.75, 0.25, 1.2)
    low_area_min: List[float] = _list(1.0, -1.4, 0.8)
    low_area_max: List[float] = _list(1.5, 0.6, 1.6)
    # Panel thickness, width and height (m): a 1.2 m x 1.8 m unitized panel.
    panel_size: List[float] = _list(0.08, 1.2, 1.8)
    # The arm: a URDF, SDF or .dmd.yaml file as a path, a file:// or a
    # package:// URL; every model it adds is loaded (an arm and its tool).
    arm_model: str = ARM_MODEL_URL
    # Packages its package:// URLs name: package.xml files or folders
    # holding one (ROS_PACKAGE_PATH is searched too).
    model_packages: List[str] = dataclasses.field(default_factory=list)
    # The arm's frame welded to the world, and its tool flange frame (a
    # name, or model::name when several models have it).
    base_frame: str = "base_link"
    flange_frame: str = "flange"
    # Pose of base_frame in the world: x, y, z (m), roll, pitch, yaw (rad);
    # zeros if the model welds itself to the world.
    base_pose: List[float] = _list(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    # Pose in flange_frame of the centre of the panel's back face, x along
    # the panel's normal (out of its front face), z up: x, y, z (m), roll,
    # pitch, yaw (rad). The default suits a flange frame with z out of its
    # face (ISO 9409, roledrake's arm); ROS-Industrial's x-out ``flange``
    # takes zeros.
    flange_to_panel: List[float] = _list(0.0, 0.0, 0.0, 0.0, -math.pi / 2,
                                         0.0)
    ik: str = ArmIkMethod.DIFFERENTIAL.value
