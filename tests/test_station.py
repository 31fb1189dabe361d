"""Tests of the plant side: the arm model, both stations, their tracking."""

import math

import numpy as np
import pytest

from pydrake.common.value import AbstractValue
from pydrake.geometry import Role
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import (
    AddMultibodyPlantSceneGraph,
    ExternallyAppliedSpatialForce,
)
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.tree import RevoluteJoint
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantValueSource,
    ConstantVectorSource,
    LogVectorOutput,
    TrajectorySource,
)

from roledrake.config import ArmTaskConfig, OneDofTaskConfig
from roledrake.station import (
    ARM_URL,
    Station,
    add_arm_station,
    add_one_dof_station,
    add_station,
    analyze_arm_path,
    configure_parser,
    minimum_jerk_motion,
)

TIME_STEP = 0.001


def _push(station: Station, force):
    """A constant force (N, world frame) at P on the panel."""
    applied = ExternallyAppliedSpatialForce()
    applied.body_index = station.panel_body.index()
    applied.p_BoBq_B = station.p_BP
    f = np.zeros(3)
    f[:len(force)] = force
    applied.F_Bq_W = SpatialForce(np.zeros(3), f)
    return ConstantValueSource(AbstractValue.Make([applied]))


def _track(task, points, durations, force, tail=0.2, as_vector=False,
           **options):
    """Drives the station along a minimum-jerk motion against a constant
    force (into ``task_force_input`` if ``as_vector``, else as a spatial
    force); returns logs."""
    builder = DiagramBuilder()
    station = add_station(builder, task, TIME_STEP, **options)
    source = builder.AddSystem(TrajectorySource(
        minimum_jerk_motion(points, durations), output_derivative_order=1,
        zero_derivatives_beyond_limits=True))
    source.set_name("desired_motion")
    builder.Connect(source.get_output_port(), station.desired_motion_input)
    push = builder.AddSystem(ConstantVectorSource(np.asarray(force, float))
                             if as_vector else _push(station, force))
    push.set_name("push")
    builder.Connect(push.get_output_port(), station.task_force_input
                    if as_vector else station.applied_force_input)
    desired = LogVectorOutput(source.get_output_port(), builder, TIME_STEP)
    measured = LogVectorOutput(station.panel_state_output, builder,
                               TIME_STEP)
    state = LogVectorOutput(station.plant.get_state_output_port(), builder,
                            TIME_STEP)
    torque = LogVectorOutput(
        station.inverse_dynamics.get_output_port_generalized_force(),
        builder, TIME_STEP)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    station.set_initial_conditions(context)
    simulator.Initialize()
    simulator.AdvanceTo(sum(durations) + tail)
    logs = [log.FindLog(context) for log in (desired, measured, state,
                                             torque)]
    return station, diagram, [log.data() for log in logs], \
        logs[0].sample_times()


# ----------------------------------------------------------------------------
# The arm model.


def test_urdf_parses_with_six_limited_actuated_revolute_joints():
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, TIME_STEP)
    (arm,) = configure_parser(Parser(plant)).AddModels(url=ARM_URL)
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base_link"))
    plant.Finalize()
    assert plant.num_positions() == 6
    assert plant.num_actuators() == 6
    joints = [plant.get_joint(i) for i in plant.GetJointIndices(arm)
              if plant.get_joint(i).num_velocities() == 1]
    assert len(joints) == 6
    actuated = {plant.get_joint_actuator(i).joint().name()
                for i in plant.GetJointActuatorIndices()}
    for joint in joints:
        assert isinstance(joint, RevoluteJoint)
        assert joint.name() in actuated
        assert np.all(np.isfinite(joint.position_lower_limits()))
        assert np.all(np.isfinite(joint.position_upper_limits()))
        assert joint.position_lower_limits()[0] < 0 < \
            joint.position_upper_limits()[0]
        assert 0 < joint.velocity_upper_limits()[0] < 10
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        assert 0 < actuator.effort_limit() < math.inf
        assert actuator.default_reflected_inertia() > 0
    # Plausible heavy-payload arm: ~750 kg moving mass, no collision shapes.
    moving = sum(plant.GetBodyByName(f"link_{i}").default_mass()
                 for i in range(1, 7))
    assert 500 < moving < 1200
    inspector = scene_graph.model_inspector()
    assert inspector.NumGeometriesWithRole(Role.kProximity) == 0
    assert inspector.NumGeometriesWithRole(Role.kIllustration) > 10
    # configure_parser is idempotent.
    configure_parser(configure_parser(Parser(plant)))


# ----------------------------------------------------------------------------
# Building and interface.


def test_stations_have_the_common_interface_and_no_continuous_state():
    for task, dim in ((OneDofTaskConfig(), 1), (ArmTaskConfig(), 3)):
        builder = DiagramBuilder()
        station = add_station(builder, task, TIME_STEP)
        assert station.dim == dim
        assert station.desired_motion_input.size() == 2 * dim
        assert station.panel_state_output.size() == 2 * dim
        assert station.applied_force_input.get_index() == \
            station.plant.get_applied_spatial_force_input_port().get_index()
        assert station.plant.time_step() == TIME_STEP
        assert station.panel_body.default_mass() == task.panel_mass
        assert station.plant.GetDefaultPositions() == pytest.approx(
            station.initial_positions)
        diagram = builder.Build()
        context = diagram.CreateDefaultContext()
        # Discrete or stateless only: the Simulator never integrates.
        assert context.num_continuous_states() == 0
        for system in diagram.GetSystems():
            assert system.get_name() and not system.get_name().startswith(
                "drake/"), system.get_name()
        inspector = station.scene_graph.model_inspector()
        assert inspector.NumGeometriesWithRole(Role.kProximity) == 0


def test_add_station_refuses_wrong_inputs():
    with pytest.raises(TypeError):
        add_station(DiagramBuilder(), object(), TIME_STEP)
    task = ArmTaskConfig(target=[1.75, 0.35, 1.2])  # opening axis not +x
    with pytest.raises(ValueError, match="task.target"):
        add_arm_station(DiagramBuilder(), task, TIME_STEP)
    with pytest.raises(ValueError, match="ik"):
        add_arm_station(DiagramBuilder(), ArmTaskConfig(), TIME_STEP,
                        ik="magic")
    with pytest.raises(ValueError, match="time_step"):
        add_one_dof_station(DiagramBuilder(), OneDofTaskConfig(), 0.0)


def test_one_dof_axis_feels_no_gravity():
    builder = DiagramBuilder()
    station = add_one_dof_station(builder, OneDofTaskConfig(), TIME_STEP)
    plant = station.plant
    context = plant.CreateDefaultContext()
    assert plant.CalcGravityGeneralizedForces(context) == pytest.approx(
        [0.0])
    assert plant.CalcMassMatrix(context)[0, 0] == pytest.approx(100.0)


def test_set_initial_conditions_puts_P_at_the_start_at_rest():
    task = ArmTaskConfig()
    builder = DiagramBuilder()
    station = add_arm_station(builder, task, TIME_STEP)
    source = builder.AddSystem(ConstantVectorSource(
        np.concatenate([task.start, np.zeros(3)])))
    builder.Connect(source.get_output_port(), station.desired_motion_input)
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    plant_context = station.plant.GetMyMutableContextFromRoot(context)
    station.plant.SetPositions(plant_context, np.full(6, 0.3))
    station.plant.SetVelocities(plant_context, np.full(6, 0.1))
    station.set_initial_conditions(context)
    sensor_context = station.panel_state_output.get_system(
    ).GetMyContextFromRoot(context)
    state = station.panel_state_output.Eval(sensor_context)
    assert state[:3] == pytest.approx(task.start, abs=1e-12)
    assert state[3:] == pytest.approx(np.zeros(3), abs=1e-12)
    X_WP = station.frame_P.CalcPoseInWorld(plant_context)
    assert X_WP.rotation().IsNearlyIdentity(1e-12)
    diff_ik_q = station.diff_ik.get_output_port().Eval(
        station.diff_ik.GetMyContextFromRoot(context))
    assert diff_ik_q == pytest.approx(station.initial_positions, abs=1e-12)


def test_arm_path_is_reachable_and_well_conditioned():
    station = add_arm_station(DiagramBuilder(), ArmTaskConfig(), TIME_STEP)
    report = analyze_arm_path(station, num_samples=61)
    # Measured: sigma_min 0.247 (at s = 0.95 m), limit margin 0.64 rad,
    # |q5| >= 0.54 rad, elbow 2.09 rad from stretched, wrist centre 1.15 m
    # from the base axis.
    assert report.min_singular_value > 0.15
    assert report.min_limit_margin > 0.3
    assert report.min_wrist_bend > 0.3
    assert report.min_elbow_bend > 1.0
    assert report.min_shoulder_offset > 0.5
    # Elbow up: the forearm pitches down, the upper arm near vertical.
    assert np.all(report.q[:, 2] > 0)
    assert np.all(np.abs(report.q[:, 1]) < 0.5)


# ----------------------------------------------------------------------------
# Tracking.


def test_one_dof_tracks_minimum_jerk_against_a_40_N_push():
    task = OneDofTaskConfig()
    _, _, (desired, measured, _, _), _ = _track(
        task, [task.start, task.entrance], [2.5], [40.0])
    error = np.abs(desired[0] - measured[0])
    # Measured 0.48 mm: the push over the servo stiffness m kp = 90 kN/m.
    assert error.max() < 1e-3
    assert error[-1] == pytest.approx(40.0 / (100.0 * 900.0), rel=0.02)
    assert measured[0, 0] == pytest.approx(task.start[0], abs=1e-12)
    assert measured[0, -1] == pytest.approx(task.entrance[0], abs=1e-3)


def test_one_dof_takes_the_push_as_a_generalized_force_bit_for_bit():
    """The loop's 1-DOF route for the hand force (a vector into the plant's
    generalized force input) moves the panel exactly as the same force
    applied as a spatial force at P; the arm has no such route."""
    task = OneDofTaskConfig()
    args = (task, [task.start, task.entrance], [1.0], [-35.0])
    station, _, spatial, _ = _track(*args, tail=0.1)
    assert station.task_force_input.get_index() == \
        station.plant.get_applied_generalized_force_input_port().get_index()
    _, _, vector, _ = _track(*args, tail=0.1, as_vector=True)
    for by_spatial, by_vector in zip(spatial, vector):
        np.testing.assert_array_equal(by_spatial, by_vector)
    assert add_station(DiagramBuilder(), ArmTaskConfig()).task_force_input \
        is None


@pytest.mark.slow
@pytest.mark.parametrize("ik", ["differential", "analytic"])
def test_arm_tracks_the_installation_path_against_a_50_N_push(ik):
    task = ArmTaskConfig()
    direction = np.array([0.6, -0.6, -0.4]) / np.linalg.norm([0.6, -0.6,
                                                              -0.4])
    station, _, (desired, measured, state, torque), times = _track(
        task, [task.start, task.entrance, task.target], [2.6, 0.9],
        50.0 * direction, ik=ik)
    assert np.abs(desired[3:]).max() > 0.8  # peak speed 0.87 m/s
    # P starts at task.start.
    assert measured[:3, 0] == pytest.approx(task.start, abs=1e-12)
    error = np.linalg.norm(desired[:3] - measured[:3], axis=0)
    # Measured 0.22 mm (both IK chains); 0.14 mm of it is the push.
    assert error.max() < 1e-3
    assert np.linalg.norm(measured[:3, -1] - task.target) < 1e-3
    # The panel orientation is held: measured 0.010 degrees.
    plant, frame_P = station.plant, station.frame_P
    context = plant.CreateDefaultContext()
    worst = 0.0
    for x in state.T[::20]:
        plant.SetPositionsAndVelocities(context, x)
        angle = frame_P.CalcPoseInWorld(context).rotation().ToAngleAxis(
        ).angle()
        worst = max(worst, math.degrees(angle))
    assert worst < 0.1
    # Joint torques stay within the actuators' limits (measured <= 26 %).
    limits = np.array([plant.get_joint_actuator(i).effort_limit()
                       for i in plant.GetJointActuatorIndices()])
    assert np.all(np.abs(torque).max(axis=1) < 0.5 * limits)
    assert times[-1] == pytest.approx(3.7)


@pytest.mark.parametrize("ik", ["differential", "analytic"])
def test_arm_refuses_a_non_finite_desired_motion(ik):
    builder = DiagramBuilder()
    station = add_arm_station(builder, ArmTaskConfig(), TIME_STEP, ik=ik)
    source = builder.AddSystem(ConstantVectorSource(
        [1.45, np.nan, 1.2, 0.0, 0.0, 0.0]))
    builder.Connect(source.get_output_port(), station.desired_motion_input)
    simulator = Simulator(builder.Build())
    station.set_initial_conditions(simulator.get_mutable_context())
    with pytest.raises(RuntimeError, match="not finite"):
        simulator.AdvanceTo(0.01)
