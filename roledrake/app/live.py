"""A person in the loop: ``roledrake live``.

The person drives the operator from the browser (keys or a gamepad, read
through Meshcat: :mod:`roledrake.systems.intent`); the rest of the loop is
the one ``roledrake run`` simulates, on one diagram, at real time. The
chosen allocator learns across the trials; after each trial the session's
trials are written as the run folder ``roledrake run`` writes
(:func:`roledrake.output.results.write_run_set`), with the live operator
named in the provenance. ``docs/guide/live.md`` describes the mapping and the keys.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Callable, List, Optional, Sequence

from roledrake.config import TASK_PHASES, Scenario

# Session keys: button label -> key code (KeyboardEvent.code).
NEXT, RESET, QUIT = "next trial (Enter)", "reset trial (R)", "quit (Q)"
SESSION_KEYS = {NEXT: "Enter", RESET: "KeyR", QUIT: "KeyQ"}
# Gamepad buttons (standard mapping): A starts the next trial, B resets,
# Start quits.
PAD_NEXT, PAD_RESET, PAD_QUIT = 0, 1, 9
# Slider labels of the on-screen readout.
TIMER, ALPHA, OES = "trial time (s)", "alpha_1", "trial OES"
# Simulated time (s) per step of the session loop, between two reads of
# the session keys.
CHUNK = 0.05
# The least real-time rate a live session runs at.
MIN_REALTIME_RATE = 0.9
# Simulated time (s) over which the machine's rate is measured first.
CALIBRATION = 1.0


class LiveRefused(ValueError):
    """The session cannot run live (printed as one line, exit 2, as the
    user's other errors)."""


@dataclasses.dataclass
class LiveOptions:
    """What ``roledrake live`` was asked for."""

    source: str = "keyboard"     # or "gamepad"
    mode: str = "velocity"       # or "force"
    out: Path = Path("roledrake-live")
    realtime_rate: float = 1.0   # 0: as fast as possible (tests)
    trials: Optional[int] = None  # end the session after this many
    argv: Sequence[str] = ()
    verbose: bool = False


def operator_name(options: LiveOptions) -> str:
    """The live operator as the provenance names it."""
    unit = "m/s" if options.mode == "velocity" else "N"
    return (f"live person ({options.source}, {options.mode} intent in "
            f"{unit} along the task path)")


class _Controls:
    """The session's buttons and gamepad buttons, as new presses."""

    def __init__(self, meshcat, source: str):
        self._meshcat, self._source = meshcat, source
        for name, code in SESSION_KEYS.items():
            meshcat.AddButton(name, code)
        self._seen = {name: 0 for name in SESSION_KEYS}
        self._pad = {}

    def pressed(self) -> set:
        found = set()
        for name in SESSION_KEYS:
            clicks = self._meshcat.GetButtonClicks(name)
            if clicks > self._seen[name]:
                found.add(name)
            self._seen[name] = clicks
        if self._source == "gamepad":
            pad = self._meshcat.GetGamepad()
            values = list(pad.button_values) if pad.index is not None else []
            for index, name in ((PAD_NEXT, NEXT), (PAD_RESET, RESET),
                                (PAD_QUIT, QUIT)):
                down = index < len(values) and values[index] > 0.5
                if down and not self._pad.get(index):
                    found.add(name)
                self._pad[index] = down
        return found


class _Readout:
    """The on-screen phase/status line (a button's label), the trial
    timer, alpha_1 and the trial's OES (sliders the loop sets)."""

    def __init__(self, meshcat):
        self._meshcat = meshcat
        self._status = None
        meshcat.AddSlider(TIMER, 0.0, 120.0, 0.01, 0.0)
        meshcat.AddSlider(ALPHA, 0.0, 1.0, 0.01, 0.0)
        meshcat.AddSlider(OES, 0.0, 10000.0, 0.1, 0.0)

    def status(self, text: str) -> None:
        if text == self._status:
            return
        if self._status is not None:
            self._meshcat.DeleteButton(self._status)
        self._meshcat.AddButton(text)
        self._status = text

    def values(self, timer: float, alpha: float, oes: float = 0.0) -> None:
        self._meshcat.SetSliderValue(TIMER, timer)
        self._meshcat.SetSliderValue(ALPHA, alpha)
        self._meshcat.SetSliderValue(OES, oes)


def _phase_name(runner, geometry) -> str:
    """The task phase the panel is in now."""
    port = runner.system.station.panel_state_output
    state = port.Eval(port.get_system().GetMyContextFromRoot(
        runner.simulator.get_context()))
    return TASK_PHASES[geometry.phase(state[:geometry.dim])]


def live_session(scenario: Scenario, options: LiveOptions,
                 say: Callable[[str], None] = print) -> int:
    """Runs a live session; returns the exit status (0).

    Raises:
        LiveRefused: the machine simulates the loop at less than
            :data:`MIN_REALTIME_RATE` of real time.
    """
    from roledrake.output.provenance import now, provenance
    from roledrake.output.results import write_run_set
    from roledrake.runner import EpisodeRunner
    from roledrake.systems.intent import LiveInput
    from roledrake.systems.metrics import TOTAL_NAMES
    from roledrake.task import TaskGeometry
    from roledrake.output.visualization import start_meshcat

    started_at = now()
    meshcat = start_meshcat(options.verbose)
    runner = EpisodeRunner(scenario, meshcat, live=LiveInput(
        meshcat, options.source, options.mode))
    simulator = runner.simulator
    context = simulator.get_context()
    alpha_port = runner.system.allocator.GetOutputPort("alpha")
    allocator_context = runner.system.allocator.GetMyContextFromRoot(context)
    oes_port = runner.system.metrics.GetOutputPort("totals")
    oes_index = TOTAL_NAMES.index("oes")
    geometry = TaskGeometry(scenario.task)
    metrics_context = runner.system.metrics.GetMyContextFromRoot(context)

    # The machine's rate on this loop, recording as a trial does.
    runner.start_episode(0, record=True)
    simulator.set_target_realtime_rate(0.0)
    wall = time.perf_counter()
    runner.advance_to(CALIBRATION)
    capacity = context.get_time() / max(time.perf_counter() - wall, 1e-9)
    runner.system.visualizer.stop_recording()
    target = options.realtime_rate
    # A session as fast as possible (a test's) promises no real time.
    needed = MIN_REALTIME_RATE * min(target, 1.0)

    def refuse(rate: float, when: str):
        raise LiveRefused(
            f"live: this machine simulates the loop at {rate:.2f} of real "
            f"time {when}; a live session needs at least {needed:.2f}")
    if target > 0 and capacity < needed:
        refuse(capacity, f"(over {CALIBRATION:g} s simulated, before the "
                         f"session)")
    say(f"Meshcat: {meshcat.web_url()}")
    say(f"machine rate on this loop: {capacity:.1f} x real time; running "
        f"at a target rate of "
        f"{options.realtime_rate if options.realtime_rate > 0 else 'max'}")
    simulator.set_target_realtime_rate(options.realtime_rate)

    controls = _Controls(meshcat, options.source)
    readout = _Readout(meshcat)
    intent = runner.system.intent
    results: List = []
    rates: List[float] = []
    # Wall time of the trial: from its start, less the pauses (s).
    running, paused, trial_wall, trial_sim = False, False, 0.0, 0.0
    trial_start = pause_start = 0.0
    readout.status("press Enter to start trial 1")
    say("waiting: Enter starts a trial, R resets it, Q quits")

    def start():
        nonlocal running, trial_wall, trial_sim, trial_start
        runner.start_episode(len(results), record=True)
        intent.start(intent.GetMyMutableContextFromRoot(
            simulator.get_mutable_context()))
        running, trial_wall, trial_sim = True, 0.0, 0.0
        trial_start = time.perf_counter()
        say(f"trial {len(results) + 1}: started")

    def finish():
        nonlocal running
        running = False
        result = runner.finish_episode()
        results.append(result)
        rate = trial_sim / trial_wall if trial_wall > 0 else float("nan")
        rates.append(rate)
        readout.values(result.completion_time if result.reached
                       else trial_sim, result.mean_alpha, result.oes)
        done = dataclasses.replace(scenario, episodes=len(results))
        origin = provenance(started_at, list(options.argv))
        origin["operator"] = operator_name(options)
        origin["realtime_rates"] = [round(r, 4) for r in rates]
        files, _ = write_run_set(options.out, done, results,
                                 runner.q_table, origin, meshcat=meshcat,
                                 visualizer=runner.system.visualizer)
        say(f"trial {len(results)}: {result.status}"
            f"{f' in {result.completion_time:.2f} s' if result.reached else ''}"
            f", OES {result.oes:.1f}, mean alpha_1 {result.mean_alpha:.2f}, "
            f"achieved real-time rate {rate:.3f}; written to {options.out}")
        readout.status(f"trial {len(results)}: {result.status}, OES "
                       f"{result.oes:.1f}; Enter: next trial")

    while True:
        pressed = controls.pressed()
        if QUIT in pressed:
            say("quit")
            break
        if meshcat.GetNumActiveConnections() == 0 and running:
            if not paused:
                pause_start = time.perf_counter()
                say("paused: no browser is connected")
                readout.status("paused: no browser connected")
                paused = True
            time.sleep(0.1)
            continue
        if paused:
            paused = False
            trial_start += time.perf_counter() - pause_start
            simulator.ResetStatistics()   # pace from now, not catch up
            say("resumed")
        if NEXT in pressed and not running:
            start()
        elif RESET in pressed and running:
            say(f"trial {len(results) + 1}: reset")
            start()
        if running:
            t0 = context.get_time()
            ended = runner.advance_to(t0 + CHUNK)
            trial_wall = time.perf_counter() - trial_start
            trial_sim += context.get_time() - t0
            if trial_sim >= CALIBRATION and len(rates) == 0 and \
                    trial_sim - (context.get_time() - t0) < CALIBRATION:
                achieved = trial_sim / trial_wall
                say(f"achieved real-time rate over the first "
                    f"{trial_sim:.1f} s: {achieved:.3f}")
                if target > 0 and achieved < needed:
                    refuse(achieved, f"over the first {trial_sim:.1f} s "
                                     f"of the first trial")
            meshcat.SetRealtimeRate(trial_sim / max(trial_wall, 1e-9))
            alpha = float(alpha_port.Eval(allocator_context)[0])
            readout.values(context.get_time(), alpha,
                           float(oes_port.Eval(metrics_context)[oes_index]))
            readout.status(f"trial {len(results) + 1}: "
                           f"{_phase_name(runner, geometry)}")
            if ended:
                finish()
                if options.trials is not None and \
                        len(results) >= options.trials:
                    break
        else:
            time.sleep(0.02)
    if rates:
        say(f"session: {len(results)} trials, achieved real-time rate "
            f"{min(rates):.3f} to {max(rates):.3f}")
    return 0
