"""The benchmark runs from one command and prints every figure."""

import csv
import io
import re
import subprocess
import sys
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).resolve().parent.parent / "benchmarks"


@pytest.mark.slow
def test_quick_benchmark_prints_every_figure(tmp_path):
    table = tmp_path / "bench.csv"
    completed = subprocess.run(
        [sys.executable, str(BENCHMARKS / "run.py"), "--quick", "--csv",
         str(table)], capture_output=True, text=True, check=True,
        timeout=300)
    out = completed.stdout
    assert "\r" not in completed.stderr     # no progress bar in a pipe
    rows = list(csv.DictReader(io.StringIO(table.read_text())))
    assert {row["unit"] for row in rows} >= {"us", "s", "ticks/s", "MB"}
    for row in rows:
        float(row["value"])
    number = r"(\d+(?:\.\d+)?)"
    for task in ("arm", "one_dof"):
        row = re.search(rf"^\| {task} \| {number} \| {number} \| {number} "
                        rf"\| {number} \| {number} \| {number} \| \d+ \|$",
                        out, re.M)
        assert row, out
        bare, full, recorded, ratio, realtime, plain = map(float,
                                                           row.groups())
        assert 0 < bare < full and recorded > 0 and plain > 0
        # The times are printed rounded to 1 us, the ratios to 0.01.
        assert (full - 0.5) / (bare + 0.5) - 0.005 <= ratio \
            <= (full + 0.5) / (bare - 0.5) + 0.005
        assert 1000.0 / (full + 0.5) - 0.005 <= realtime \
            <= 1000.0 / (full - 0.5) + 0.005
        breakdown = out.split(f"Breakdown, {task}")[1]
        assert re.search(rf"^\| role_allocator \| – \| {number} \|$",
                         breakdown, re.M), breakdown
        assert re.search(rf"^\| Drake C\+\+ .* \| -?{number} \| "
                         rf"-?{number} \|$", breakdown, re.M), breakdown
    assert re.search(rf"arm learning run, 2 episodes .* \| {number} s .*"
                     rf"episodes: 2 (time limit|reached)\) \|$", out, re.M), out
    for workers in ("1 worker process", "2 worker processes"):
        assert re.search(rf"{workers} \| {number} ticks/s", out), out
    assert re.search(rf"arm memory, 5 consecutive episodes .* growth "
                     rf"[+-]{number} MB; 0 failures", out), out
    for system in ("operator update, optimised (its C++ tick)",
                   "metrics update, C++ SymbolicVectorSystem",
                   "panel sensor, frame P (optimised)"):
        assert re.search(rf"^\| {re.escape(system)} \| {number} \|$", out,
                         re.M), out
    if "No sampling profile" not in out:  # Linux perf is there
        profile = out.split("Where a tick's CPU time goes, arm")[1]
        for part in ("plant step", "differential IK (QP)",
                     "cache invalidation (DependencyTracker)"):
            assert re.search(rf"^\| {re.escape(part)} \| {number} \| "
                             rf"{number} \|$", profile, re.M), profile
        samples = re.search(r"^\| samples \| (\d+) \| (\d+) \|$", profile,
                            re.M)
        assert samples and min(map(int, samples.groups())) > 0, profile
    assert "drake 1.51.1" in out


def test_profile_sorts_a_sample_by_its_innermost_named_frame():
    sys.path.insert(0, str(BENCHMARKS))
    import tick_profile as p
    drake = "/x/pydrake/lib/libdrake.so"
    binding = "/x/pydrake/systems/framework.so"
    python = "/x/lib/libpython3.11.so.1.0"
    advance = ("drake::systems::Simulator<double>::AdvanceTo", drake)
    tracker = ("drake::systems::DependencyTracker::NotifySubscribers", drake)
    ik = ("drake::multibody::DifferentialInverseKinematicsIntegrator::"
          "Integrate", drake)
    eval_port = ("drake::systems::Diagram<double>::EvalSubsystemOutputPort",
                 drake)
    assert p.classify([tracker, ik]) == p.INVALIDATION
    assert p.classify([("malloc", "/lib/libc.so.6"), ik]) == \
        "differential IK (QP)"
    assert p.classify([eval_port]) == p.FRAMEWORK
    assert p.classify([("pybind11::cast", binding), eval_port]) == p.PYBIND
    # Drake code that a Python callback calls counts for the callback.
    assert p.classify([eval_port, ("x", binding), ("y", python)]) == \
        p.PYTHON

    def block(stamp, *frames):
        return "\n".join([f"  {stamp}:"] + [f"\t 1f {symbol} ({dso})"
                                           for symbol, dso in frames])
    text = "\n\n".join([
        block(1.5, ik, advance, ("cfunction_call", python)),
        block(1.6, ("_PyEval_EvalFrameDefault", python)),  # no AdvanceTo
        block(1.7, ("memcpy", "/lib/libc.so.6")),
        block(3.0, ik, advance),  # outside the window
    ])
    counts = p.parse_perf_script(text, (1.0, 2.0))
    assert counts == {"differential IK (QP)": 1, p.PYTHON: 1, p.UNWOUND: 1}


@pytest.mark.slow
def test_tick_cost_prints_both_costs_and_their_ratio():
    completed = subprocess.run(
        [sys.executable, str(BENCHMARKS / "tick_cost.py"), "--task",
         "one_dof", "--seconds", "0.05", "--repeat", "1"],
        capture_output=True, text=True, check=True, timeout=300)
    found = re.search(r"^one_dof: \(a\) ([\d.]+) \(b\) ([\d.]+) CPU us/tick, "
                      r"\(b\)/\(a\) ([\d.]+) ", completed.stdout, re.M)
    assert found, completed.stdout
    bare, full, ratio = map(float, found.groups())
    assert 0 < bare < full
    assert abs(ratio - full / bare) <= 0.01 + 0.1 * ratio / bare
