"""The plant side of the loop: the panel, the arm carrying it, its tracking.

A *station* stands in for the robot hardware in a roledrake diagram: a
discrete :class:`~pydrake.multibody.plant.MultibodyPlant` (with its
:class:`~pydrake.geometry.SceneGraph`) holding the curtain-wall panel, and the
tracking controller that makes the panel reference point P (the paper's laser
point, the centre of the panel's front face) follow a desired world position
and velocity. Both tasks give the same :class:`Station` interface:

* ``desired_motion_input``: ``[p_d, v_d]`` (m, m/s), P's desired world
  position and velocity (``dim`` values each);
* ``panel_state_output``: ``[p_WP, v_WP]`` (m, m/s), P's measured world
  position and velocity;
* ``applied_force_input``: the plant's applied spatial force input (a list of
  :class:`~pydrake.multibody.plant.ExternallyAppliedSpatialForce`), where the
  simulated operator's hand force enters;
* ``task_force_input``: (1-DOF only, else None) the same force as a vector
  in task coordinates, ``dim`` N: the plant's applied generalized force
  input, which spares the loop a per-tick Python packing of the force.

Tasks (see ``docs/reference/arm.md``):

* ``one_dof`` (:func:`add_one_dof_station`): the paper's Eq. 1, a panel of
  mass ``task.panel_mass`` on a prismatic joint along world x, q = the
  position of P. Joint-space inverse dynamics tracks ``[p_d, v_d]``. Only
  C++ systems.
* ``arm`` (:func:`add_arm_station`): the panel welded to the tool flange of
  roledrake's 6-DOF arm (``roledrake/models/roledrake_arm.urdf``) in front
  of a curtain-wall frame. ``[p_d, v_d]`` -> desired pose of P (start
  orientation held) -> differential IK -> discrete differentiator -> inverse
  dynamics (the plant itself, payload included) -> joint torques.

The joint-space tracking law is that of Drake's InverseDynamicsController
with ki = 0 (kp = ``task.tracking_kp``, kd = ``task.tracking_kd``), built from
InverseDynamics and a discrete linear law so that the station has no
continuous state (see :func:`_add_tracking_controller`). Both stations feed
the desired acceleration forward (a backward difference of the desired
velocity); without it the tracking error is about ``acceleration / kp``
(1-2.5 mm here). Pass ``acceleration_feedforward=False`` for the bare
``[p_d, v_d]`` tracking.

Every station system is discrete (period ``time_step``) or stateless, so a
Simulator jumps from tick to tick without integrating.

Parts: ``base`` (the Station handle, the plant, the tracking controller, the
model package), ``scenery``, ``one_dof``, ``arm`` (its systems and
:func:`add_arm_station`) and ``kinematics`` (the arm's IK and path check).
"""

from __future__ import annotations

from typing import Optional, Union

from pydrake.systems.framework import DiagramBuilder

from roledrake.config import ArmTaskConfig, OneDofTaskConfig
from roledrake.station.arm import (
    ARM_URL,
    AnalyticArmIK,
    DesiredPanelPose,
    PanelPointState,
    add_arm_station,
)
from roledrake.station.base import (
    PACKAGE_NAME,
    Station,
    configure_parser,
    models_directory,
)
from roledrake.station.kinematics import (
    ARM_BASE_FRAME,
    ARM_FLANGE_FRAME,
    ARM_JOINTS,
    ArmGeometry,
    ArmPathReport,
    analyze_arm_path,
    solve_arm_ik,
)
from roledrake.station.one_dof import add_one_dof_station
from roledrake.trajectories import minimum_jerk_motion

__all__ = [
    "ARM_BASE_FRAME",
    "ARM_FLANGE_FRAME",
    "ARM_JOINTS",
    "ARM_URL",
    "AnalyticArmIK",
    "ArmGeometry",
    "ArmPathReport",
    "DesiredPanelPose",
    "PACKAGE_NAME",
    "PanelPointState",
    "Station",
    "add_arm_station",
    "add_one_dof_station",
    "add_station",
    "analyze_arm_path",
    "configure_parser",
    "minimum_jerk_motion",
    "models_directory",
    "solve_arm_ik",
]


def add_station(builder: DiagramBuilder,
                task: Union[ArmTaskConfig, OneDofTaskConfig],
                time_step: float = 0.001, panel_sensor: Optional[type] = None,
                **options) -> Station:
    """Adds the station for ``task``: :func:`add_arm_station` for an
    :class:`ArmTaskConfig`, :func:`add_one_dof_station` for a
    :class:`OneDofTaskConfig`; ``options`` go to that function (the arm's
    ``ik`` defaults to ``task.ik``; ``panel_sensor``, if not None, goes to
    the arm: the 1-DOF plant state is the panel state, with no sensor)."""
    if isinstance(task, ArmTaskConfig):
        options.setdefault("ik", task.ik)
        if panel_sensor is not None:
            options["panel_sensor"] = panel_sensor
        return add_arm_station(builder, task, time_step, **options)
    if isinstance(task, OneDofTaskConfig):
        return add_one_dof_station(builder, task, time_step, **options)
    raise TypeError(f"task: expected ArmTaskConfig or OneDofTaskConfig "
                    f"(got {type(task).__name__})")
