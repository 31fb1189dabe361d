"""``roledrake live`` driven headless: Chromium (Playwright) opens the
Meshcat page and presses the keys a person would; a Gamepad API shim in the
page stands in for a gamepad. The session runs faster than real time
(``--realtime-rate 0``) through the same input path."""

import math
import os
import queue
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

CHROMIUM = shutil.which("chromium")
try:
    import playwright.sync_api as playwright
except ImportError:  # pragma: no cover
    playwright = None
browser_test = pytest.mark.skipif(
    CHROMIUM is None or playwright is None,
    reason="needs Debian chromium on PATH ('chromium') and the playwright "
           "package; the live tests drive the browser")

ROOT = Path(__file__).parents[1]
# A stick pushed half-way right, as the browser's Gamepad API reports it.
GAMEPAD_SHIM = """
window.__pad = {axes: [0, 0, 0, 0], buttons: Array(17).fill(0)};
navigator.getGamepads = () => [{
  index: 0, connected: true, id: "shim", mapping: "standard",
  axes: window.__pad.axes,
  buttons: window.__pad.buttons.map(v => ({value: v, pressed: v > 0.5}))
}];
"""


class Session:
    """A ``roledrake live`` process and its output lines."""

    def __init__(self, *args):
        env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONUNBUFFERED="1")
        self.process = subprocess.Popen(
            [sys.executable, "-m", "roledrake", "live", *args],
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
            env=env)
        self.lines = []
        self._queue = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.process.stdout:
            self._queue.put(line.rstrip("\n"))
        self._queue.put(None)

    def wait_for(self, text, timeout=40.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            try:
                line = self._queue.get(timeout=0.2)
            except queue.Empty:
                continue
            if line is None:
                break
            self.lines.append(line)
            if text in line:
                return line
        raise AssertionError(f"no {text!r} in:\n" + "\n".join(self.lines))

    def close(self):
        if self.process.poll() is None:
            self.process.kill()
        self.process.wait(timeout=10)


def _open(browser, url, shim=False):
    page = browser.new_page(viewport={"width": 1200, "height": 800})
    if shim:
        page.add_init_script(GAMEPAD_SHIM)
    page.goto(url)
    # The keys work once the session's buttons have arrived.
    page.get_by_text("next trial (Enter)").wait_for(timeout=30000)
    page.wait_for_timeout(300)
    return page


def _check_folder(out):
    from roledrake.output.results import load
    run = load(out)
    assert run.summary["provenance"]["operator"].startswith("live person")
    for name in ("episodes.csv", "series.csv.gz", "policy.npz",
                 "recording.html"):
        assert (out / name).is_file(), name
    return run


@pytest.mark.slow
@browser_test
def test_keyboard_trial_reaches_the_target_and_alpha_learns(tmp_path):
    out = tmp_path / "live"
    session = Session("--task", "one_dof", "--realtime-rate", "0",
                      "--out", str(out))
    try:
        url = session.wait_for("Meshcat: ").split("Meshcat: ")[1]
        session.wait_for("waiting")
        with playwright.sync_playwright() as driver:
            browser = driver.chromium.launch(executable_path=CHROMIUM)
            page = _open(browser, url)
            page.keyboard.press("Enter")
            session.wait_for("trial 1: started")
            for _ in range(4):              # 0.4 m/s along the path
                page.keyboard.press("ArrowRight")
            line = session.wait_for("trial 1: ")
            while "OES" not in line:
                line = session.wait_for("trial 1: ")
            assert "reached" in line, line
            page.keyboard.press("KeyQ")
            session.wait_for("quit")
            browser.close()
        assert session.process.wait(timeout=20) == 0
    finally:
        session.close()
    assert any("achieved real-time rate" in line for line in session.lines)
    run = _check_folder(out)
    episode = run.episodes[0]
    assert episode.reached
    alpha = episode.series["alpha"]
    assert np.ptp(alpha) > 0.0, "the learning allocator changed alpha_1"


@pytest.mark.slow
@browser_test
def test_gamepad_stick_drives_the_trial(tmp_path):
    out = tmp_path / "pad"
    session = Session("--task", "one_dof", "--realtime-rate", "0",
                      "--input", "gamepad", "--trials", "1",
                      "--out", str(out))
    try:
        url = session.wait_for("Meshcat: ").split("Meshcat: ")[1]
        session.wait_for("waiting")
        with playwright.sync_playwright() as driver:
            browser = driver.chromium.launch(executable_path=CHROMIUM)
            page = _open(browser, url, shim=True)
            page.evaluate("window.__pad.buttons[0] = 1")   # A: start
            session.wait_for("trial 1: started")
            page.evaluate("window.__pad.buttons[0] = 0;"
                          "window.__pad.axes[0] = 0.5")
            line = session.wait_for("trial 1: ")
            while "OES" not in line:
                line = session.wait_for("trial 1: ")
            assert "reached" in line, line
            browser.close()
        assert session.process.wait(timeout=20) == 0
    finally:
        session.close()
    run = _check_folder(out)
    assert run.episodes[0].reached
    assert math.isfinite(run.episodes[0].oes)


def _planner_update(mode, intent, panel_state, perceived, arc=None):
    """One update of an IntentPlanner on the 1-DOF task: (plan, arc)."""
    from roledrake.config import load_scenario
    from roledrake.systems.intent import IntentPlanner
    from roledrake.task import TaskGeometry
    scenario = load_scenario(None, [], task="one_dof")
    planner = IntentPlanner(scenario.operator, TaskGeometry(scenario.task),
                            0.01, False, mode)
    context = planner.CreateDefaultContext()
    for name, value in (("intent", [intent]), ("panel_state", panel_state),
                        ("perceived", [perceived]), ("aim_noise", [0.0])):
        planner.GetInputPort(name).FixValue(context, value)
    if arc is not None:
        context.SetDiscreteState(2, [arc])
    state = planner.EvalUniquePeriodicDiscreteUpdate(context)
    return state.get_vector(0).value(), state.get_vector(2).value()[0]


def test_a_force_intent_saturates_at_the_operators_maximum_force():
    plan, _ = _planner_update("force", 1e4, [0.5, 0.0], 0.5)
    # The spring's anchor: command K (anchor - p) = 150 N at 300 N/m.
    assert plan[0] == pytest.approx(0.5 + 150.0 / 300.0)
    assert plan[0] == plan[1]


def test_a_speed_intent_moves_the_reference_on_a_leash():
    plan, arc = _planner_update("velocity", 0.4, [0.0, 0.0], 0.0)
    assert arc == pytest.approx(0.004)        # 0.4 m/s for 10 ms
    assert plan[1] == pytest.approx(0.004)
    # The reference never runs more than 0.1 m ahead of the perceived
    # panel, and never beyond the target (1.5 m).
    _, arc = _planner_update("velocity", 10.0, [0.0, 0.0], 0.0, arc=0.1)
    assert arc == pytest.approx(0.1)
    _, arc = _planner_update("velocity", 0.8, [1.5, 0.0], 1.5, arc=1.5)
    assert arc == pytest.approx(1.5)


def test_live_refuses_a_machine_slower_than_real_time(tmp_path, capsys,
                                                      monkeypatch):
    import roledrake.app.live
    from roledrake.app.cli import main
    monkeypatch.setattr(roledrake.app.live, "MIN_REALTIME_RATE", 1e6)
    status = main(["live", "--task", "one_dof", "--out",
                   str(tmp_path / "out")])
    assert status == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1 and "of real time" in error[0], error
