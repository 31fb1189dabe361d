"""Where the CPU time of a 1 kHz tick goes, from a sampling profile.

``python benchmarks/tick_profile.py`` runs episode 0 of the default arm
scenario (b) and the bare arm station (a) (the same desired motion,
replayed; see ``benchmarks/run.py``) under ``perf record`` (Linux
``perf``, user space only) and sorts every sample taken inside
``Simulator::AdvanceTo`` by the innermost stack frame that names one of
the categories below; µs per tick are the category's share of the
samples times the CPU time of the run per tick (measured with the
profiler attached, so a little above an unprofiled run).

Categories (first match from the innermost frame outwards):

* cache invalidation: Drake's ``DependencyTracker`` (marking cached values
  out of date when time or state changes);
* Python: the interpreter and numpy, i.e. the body of roledrake's Python
  callbacks and the runner's checks;
* pybind: pydrake's binding modules (argument and result conversion,
  the GIL) between C++ and Python;
* the plant step, the differential IK (its QP), SymbolicVectorSystem
  evaluation, InverseDynamics, loggers, RandomSources, other C++
  primitives (named systems);
* framework: what is left in libdrake (event dispatch and scheduling,
  port evaluation and cache look-ups, context plumbing) and the C/C++
  runtime (malloc) under it.

``--task one_dof`` profiles the 1-DOF model instead; ``--seconds`` sets
the simulated time of each run.
"""

from __future__ import annotations

import argparse
import os
import pickle
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path
from typing import List

HERE = Path(__file__).resolve().parent

# (category, substrings of a frame's symbol) in order of precedence; each
# names the frames through which Drake enters that part, so that what it
# calls (kinematics, malloc) counts for it.
SYMBOL_RULES = [
    ("plant step", ("CalcStepUnrestricted", "DiscreteUpdateManager",
                    "SapDriver", "CompliantContactManager",
                    "CalcActuationInput")),
    ("differential IK (QP)", ("DifferentialInverseKinematics",)),
    ("SymbolicVectorSystem", ("SymbolicVectorSystem",)),
    ("InverseDynamics", ("InverseDynamics",)),
    ("loggers", ("VectorLogSink",)),
    ("RandomSources", ("RandomSource",)),
    ("other C++ primitives", ("ZeroOrderHold", "Multiplexer",
                              "Demultiplexer", "AffineSystem",
                              "LinearSystem", "Adder<", "Gain<",
                              "Saturation<", "DiscreteTimeDelay",
                              "PassThrough", "StateInterpolator",
                              "DiscreteDerivative", "ConstantValueSource",
                              "ConstantVectorSource", "TrajectorySource")),
]
# Libraries (file names) of the interpreter and numpy.
PYTHON_DSOS = ("libpython", "_multiarray_umath", "_umath")
INVALIDATION = "cache invalidation (DependencyTracker)"
FRAMEWORK = "framework (event dispatch, port evaluation, cache look-ups)"
PYBIND = "pybind (C++ <-> Python conversion)"
PYTHON = "Python callbacks and runner checks (their Drake calls included)"
UNWOUND = "not attributed (a stack that stops in the C runtime)"
ORDER = ["plant step", "differential IK (QP)", "SymbolicVectorSystem",
         "InverseDynamics", "loggers", "RandomSources",
         "other C++ primitives", INVALIDATION, FRAMEWORK, PYBIND, PYTHON,
         UNWOUND]


def _is_python(dso: str) -> bool:
    return any(name in os.path.basename(dso) for name in PYTHON_DSOS)


def _is_binding(dso: str) -> bool:
    return "/pydrake/" in dso and not os.path.basename(dso).startswith(
        "libdrake")


def classify(frames) -> str:
    """The category of one sample, ``frames`` its (symbol, dso) pairs from
    the innermost outwards: cache invalidation wherever it is called from;
    else the innermost frame that is Python, a binding or a named part;
    Drake code reached through a binding (a callback's call into Drake)
    counts for the Python callbacks."""
    in_drake = False
    for symbol, dso in frames:
        if "DependencyTracker" in symbol:
            return INVALIDATION
    for symbol, dso in frames:
        if _is_python(dso):
            return PYTHON
        if _is_binding(dso):
            return PYTHON if in_drake else PYBIND
        for category, needles in SYMBOL_RULES:
            if any(needle in symbol for needle in needles):
                return category
        in_drake = in_drake or os.path.basename(dso).startswith("libdrake")
    return FRAMEWORK


def parse_perf_script(text: str, window) -> Counter:
    """Samples per category of ``perf script -F time,ip,sym,dso`` output,
    of the samples taken in ``window`` (start, end; CLOCK_MONOTONIC s).

    A sample whose stack reaches ``Simulator::AdvanceTo`` is classified
    by the frames below it. The interpreter has no frame pointers, so a
    stack that starts in Python (or in Drake called from Python) ends
    there: such a sample, taken while the timed AdvanceTo ran, is a
    Python callback's (the runner checks' included). A stack that stops in
    the C runtime (malloc, memcpy: no frame pointers either) before any
    Python or Drake frame is left unattributed.
    """
    counts = Counter()
    for block in text.split("\n\n"):
        lines = block.strip("\n").splitlines()
        if not lines:
            continue
        stamp = lines[0].strip().rstrip(":")
        try:
            when = float(stamp)
        except ValueError:
            continue
        if not window[0] <= when <= window[1]:
            continue
        frames = []
        for line in lines[1:]:
            parts = line.strip().split(None, 1)
            if len(parts) < 2:
                continue
            symbol, _, dso = parts[1].rpartition(" (")
            frames.append((symbol, dso.rstrip(")")))
        inside = [i for i, (symbol, _) in enumerate(frames)
                  if "Simulator<double>::AdvanceTo" in symbol]
        if inside:  # only what AdvanceTo calls, not who calls it
            counts[classify(frames[:inside[0]])] += 1
        elif any(_is_binding(dso) or _is_python(dso) for _, dso in frames):
            counts[PYTHON] += 1
        else:
            counts[UNWOUND] += 1
    return counts


def run_target(task: str, which: str, seconds: float, out: str) -> None:
    """Runs (a) or (b) once to warm up, then once timed (AdvanceTo only);
    writes the CPU µs per tick and the CLOCK_MONOTONIC window of the timed
    AdvanceTo to ``out``."""
    sys.path.insert(0, str(HERE))
    from replay import record_desired_motion, replay_duration, scenario_for
    from station import station_simulator

    from roledrake.runner import EpisodeRunner
    scenario = scenario_for(task, seconds)
    if which == "b":
        runner = EpisodeRunner(scenario)
        runner.run_episode(0)
        runner.start_episode(0)
        advance = runner.advance_to
        duration = seconds
    else:
        motion = record_desired_motion(scenario)
        duration = replay_duration(motion, scenario)
        advance = station_simulator(scenario.task, scenario.time_step,
                                    duration=duration,
                                    motion=motion).AdvanceTo
    clock = time.CLOCK_MONOTONIC
    begin, started = time.clock_gettime(clock), time.process_time()
    advance(duration)
    cpu, end = time.process_time() - started, time.clock_gettime(clock)
    ticks = round(duration / scenario.time_step)
    Path(out).write_bytes(pickle.dumps((cpu / ticks * 1e6, (begin, end))))


def profile(task: str, which: str, seconds: float):
    """(CPU µs per tick, Counter of samples) of one profiled run."""
    with tempfile.TemporaryDirectory() as folder:
        data, result = os.path.join(folder, "perf.data"), os.path.join(
            folder, "cpu.pkl")
        subprocess.run(
            ["perf", "record", "-q", "-k", "CLOCK_MONOTONIC", "-F", "2000",
             "-g", "-o", data, sys.executable, __file__, "--target", which,
             "--task", task, "--seconds", str(seconds), "--out", result],
            check=True, stdout=subprocess.DEVNULL)
        text = subprocess.run(
            ["perf", "script", "-i", data, "-F", "time,ip,sym,dso"],
            check=True, capture_output=True, text=True).stdout
        cpu, window = pickle.loads(Path(result).read_bytes())
        return cpu, parse_perf_script(text, window)


def available() -> bool:
    """True if ``perf`` is on PATH and may profile this user's processes."""
    if shutil.which("perf") is None:
        return False
    probe = subprocess.run(["perf", "record", "-q", "-o", os.devnull,
                            "true"], capture_output=True)
    return probe.returncode == 0


def table(task: str, seconds: float) -> List[str]:
    """The profile of (a) and (b) as markdown table lines."""
    columns = {which: profile(task, which, seconds) for which in ("a", "b")}
    lines = ["| part | (a) bare station | (b) full diagram |", "|---|---|---|"]
    shares = {}
    for which, (cpu, counts) in columns.items():
        total = sum(counts.values()) or 1
        shares[which] = {name: cpu * n / total for name, n in counts.items()}
    for name in ORDER:
        cells = [f"{shares[w].get(name, 0.0):.1f}" for w in ("a", "b")]
        lines.append(f"| {name} | {cells[0]} | {cells[1]} |")
    lines.append(f"| total (CPU with the profiler attached) | "
                 f"{columns['a'][0]:.1f} | {columns['b'][0]:.1f} |")
    lines.append(f"| samples | {sum(columns['a'][1].values())} | "
                 f"{sum(columns['b'][1].values())} |")
    return lines


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--task", default="arm", choices=["arm", "one_dof"])
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--target", choices=["a", "b"], help=argparse.SUPPRESS)
    parser.add_argument("--out", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.target:
        run_target(args.task, args.target, args.seconds, args.out)
        return
    if not available():
        sys.exit("tick_profile.py: needs Linux perf, allowed to profile this "
                 "user's processes (kernel.perf_event_paranoid <= 2)")
    print("\n".join(table(args.task, args.seconds)))


if __name__ == "__main__":
    main()
