"""The second-arm route of docs/reference/arm.md ("Another arm"): a user's URDF with
its own package.xml (its mesh is a package:// URL), its frames and base
pose given in the config, differential IK, run from the command line; and
the variants a user meets (paths and URLs, ROS_PACKAGE_PATH, an x-out
flange, a world-welded model, arm and tool as two models)."""

import csv
import os
from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from roledrake.app.cli import main
from roledrake.config import ConfigError, load_scenario
from roledrake.station import add_station, analyze_arm_path

DATA = Path(__file__).parent / "data"
PACKAGE = DATA / "ur_like_description"
CONFIG = PACKAGE / "config" / "ur_like.yaml"
URDF = PACKAGE / "urdf" / "ur_like.urdf"


@pytest.fixture
def in_repository(monkeypatch):
    """The example's relative paths are from the repository root."""
    monkeypatch.chdir(DATA.parent.parent)


@pytest.mark.slow
def test_the_example_runs_from_the_command_line(in_repository, tmp_path,
                                                capsys):
    assert main(["run", "--config", str(CONFIG), "--episodes", "1",
                 "--set", "task.time_limit=0.3", "--no-record", "--quiet",
                 "--out", str(tmp_path)]) == 0
    with open(tmp_path / "episodes.csv") as stream:
        (row,) = csv.DictReader(stream)
    assert row["status"] == "time limit"
    assert 0 < float(row["max_tracking_error_m"]) < 1e-3


def test_the_example_arm_holds_the_panel_face_on(in_repository):
    scenario = load_scenario(CONFIG)
    station = add_station(DiagramBuilder(), scenario.task)
    context = station.plant.CreateDefaultContext()
    station.plant.SetPositions(context, station.initial_positions)
    X_WP = station.frame_P.CalcPoseInWorld(context)
    np.testing.assert_allclose(X_WP.translation(), scenario.task.start,
                               atol=1e-9)
    np.testing.assert_allclose(X_WP.rotation().matrix(), np.eye(3),
                               atol=1e-9)
    report = analyze_arm_path(station, num_samples=21)
    assert report.min_singular_value > 0.05
    assert report.min_wrist_bend is None   # not roledrake's layout


@pytest.mark.parametrize("arm_model", [
    str(URDF), URDF.as_uri(), os.path.relpath(URDF, DATA.parent.parent)])
def test_a_path_or_a_file_url_names_the_model(in_repository, arm_model):
    scenario = load_scenario(CONFIG, [f"task.arm_model={arm_model}"])
    assert add_station(DiagramBuilder(), scenario.task).dim == 3


def test_ros_package_path_finds_the_package(in_repository, monkeypatch):
    with pytest.raises(ConfigError, match="unknown package"):
        load_scenario(CONFIG, ["task.model_packages=[]"])
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(DATA))
    load_scenario(CONFIG, ["task.model_packages=[]"])


def test_an_x_out_flange_needs_its_transform(in_repository):
    with pytest.raises(ConfigError, match="task.flange_to_panel.*edge-on"):
        load_scenario(CONFIG, ["task.flange_frame=flange"])
    scenario = load_scenario(CONFIG, ["task.flange_frame=flange",
                                      "task.flange_to_panel=[0, 0, 0, 0, "
                                      "0, 0]"])
    default = load_scenario(CONFIG)
    q0 = [add_station(DiagramBuilder(), s.task).initial_positions
          for s in (scenario, default)]
    np.testing.assert_allclose(q0[0], q0[1], atol=1e-6)   # tool0 = flange


def test_a_world_welded_model_takes_no_base_pose(in_repository, tmp_path):
    welded = tmp_path / "welded.urdf"
    welded.write_text(URDF.read_text().replace(
        '<robot name="ur_like">',
        '<robot name="ur_like">\n  <link name="world"/>\n  <joint '
        'name="world_base" type="fixed"><parent link="world"/><child '
        'link="base_link"/><origin xyz="0.6 -0.35 0"/></joint>'))
    scenario = load_scenario(CONFIG, [f"task.arm_model={welded}",
                                      "task.base_pose=[0, 0, 0, 0, 0, 0]"])
    station = add_station(DiagramBuilder(), scenario.task)
    default = add_station(DiagramBuilder(), load_scenario(CONFIG).task)
    np.testing.assert_allclose(station.initial_positions,
                               default.initial_positions, atol=1e-6)


def test_arm_and_tool_as_two_models(in_repository):
    scenario = load_scenario(CONFIG, [
        f"task.arm_model={PACKAGE / 'config' / 'arm_with_tool.dmd.yaml'}",
        "task.flange_frame=plate_tool::plate_face"])
    station = add_station(DiagramBuilder(), scenario.task)
    assert station.plant.num_positions() == 6
    assert station.plant.HasBodyNamed("plate")


def _seven_dof_urdf() -> str:
    """ur_like with an upper-arm roll joint half way along the upper arm:
    a redundant 7-DOF arm."""
    text = URDF.read_text()
    text = text.replace(
        '<parent link="upper_arm_link"/><child link="forearm_link"/>\n'
        '    <origin xyz="0 -0.15 0.9"',
        '<parent link="upper_arm_roll_link"/><child link="forearm_link"/>\n'
        '    <origin xyz="0 -0.15 0.45"')
    roll = (
        '  <link name="upper_arm_roll_link"><inertial><mass value="2"/>'
        '<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" '
        'izz="0.01"/></inertial></link>\n'
        '  <joint name="upper_arm_roll_joint" type="revolute">\n'
        '    <parent link="upper_arm_link"/>'
        '<child link="upper_arm_roll_link"/>\n'
        '    <origin xyz="0 0 0.45"/><axis xyz="0 0 1"/>\n'
        '    <limit lower="-3.14" upper="3.14" velocity="2.0" '
        'effort="20000"/>\n  </joint>\n'
        '  <transmission name="upper_arm_roll_transmission">\n'
        '    <type>transmission_interface/SimpleTransmission</type>\n'
        '    <joint name="upper_arm_roll_joint"><hardwareInterface>'
        'EffortJointInterface</hardwareInterface></joint>\n'
        '    <actuator name="upper_arm_roll_motor"><mechanicalReduction>1'
        '</mechanicalReduction></actuator>\n  </transmission>\n')
    assert "upper_arm_roll_link\"/><child" in text
    return text.replace("</robot>", roll + "</robot>")


def test_a_seven_dof_arm_runs_the_loop(in_repository, tmp_path):
    seven = tmp_path / "seven.urdf"
    seven.write_text(_seven_dof_urdf())
    scenario = load_scenario(CONFIG, [f"task.arm_model={seven}",
                                      "episodes=1", "task.time_limit=0.2",
                                      "visualization.record=false"])
    station = add_station(DiagramBuilder(), scenario.task)
    assert station.plant.num_positions() == 7
    assert analyze_arm_path(station, num_samples=11).min_singular_value > 0
    from roledrake.runner import EpisodeRunner
    result = EpisodeRunner(scenario).run_episode(0)
    assert result.status == "time limit"
    assert result.max_tracking_error < 1e-3
