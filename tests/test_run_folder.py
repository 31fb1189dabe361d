"""The run folder: strict JSON with provenance, no stale files, the learned
policy kept, loaded and evaluated bit for bit like the reproduction's
greedy evaluation, and the completed episodes kept after Ctrl-C."""

import csv
import io
import json
import math
import signal
import subprocess
import sys

import numpy as np
import pytest

from roledrake import experiments as ex
from roledrake.app.cli import main
from roledrake.config import dump_scenario
from roledrake.output.results import OldFormatError, column, load, strict_json
from roledrake.sweep import run_scenario, run_sweep

# A 1-DOF run of 0.4 s installations (about 0.1 s of compute each).
RUN = ["run", "--task", "one_dof", "--no-record", "--set",
       "task.time_limit=0.4", "--set", "learning.period=0.002"]
QUICK = [*RUN, "--quiet"]


def _reject_constant(name):
    raise ValueError(f"not strict JSON: {name}")


def test_strict_json_writes_null_for_missing_figures():
    text = strict_json({"a": math.nan, "b": [math.inf, 1.5], "c": None})
    assert json.loads(text, parse_constant=_reject_constant) == {
        "a": None, "b": [None, 1.5], "c": None}


@pytest.mark.slow
def test_a_rerun_clears_its_own_stale_files_only_and_writes_strict_json(
        tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    # The user's files, which no roledrake command wrote (issue 26: `run
    # --no-record` deleted a recording.html put there).
    for name in ("recording.html", "evaluation.csv", "notes.txt"):
        (out / name).write_text("the user's\n")
    assert main([*QUICK, "--episodes", "1", "--series", "--out",
                 str(out)]) == 0
    assert (out / "series.csv.gz").is_file()
    capsys.readouterr()
    assert main([*QUICK, "--episodes", "2", "--no-series", "--out",
                 str(out)]) == 0
    printed = capsys.readouterr().out
    # series.csv.gz, written by the first run and not by this one, is
    # removed; the user's files are not.
    assert sorted(path.name for path in out.iterdir()) == [
        "episodes.csv", "evaluation.csv", "last_episode.csv",
        "last_episode.png", "learning_curve.png", "manifest.json",
        "notes.txt", "policy.npz", "recording.html", "scenario.yaml",
        "summary.json"]
    for name in ("recording.html", "evaluation.csv", "notes.txt"):
        assert (out / name).read_text() == "the user's\n"
    assert ("removed from an earlier run in " in printed
            and "series.csv.gz" in printed)
    assert sorted(json.loads((out / "manifest.json").read_text())[
        "files"]) == ["episodes.csv", "last_episode.csv", "last_episode.png",
                      "learning_curve.png", "policy.npz", "scenario.yaml",
                      "summary.json"]
    summary = json.loads((out / "summary.json").read_text(),
                         parse_constant=_reject_constant)
    # No episode reaches the target in 0.4 s: no completion time.
    assert summary["completion_time_s_last_mean"] is None
    assert summary["partial"] is False
    origin = summary["provenance"]
    assert origin["drake"] == "1.51.1" and origin["cpu_count"] >= 1
    assert origin["command"][:2] == ["roledrake", "run"]
    assert origin["started"] <= origin["ended"]
    with np.load(out / "policy.npz", allow_pickle=False) as policy:
        assert policy["q_table"].shape == (625, 6)
        assert int(policy["episodes_done"]) == 2
    # show prints what run printed, and where it came from.
    assert main(["show", str(out)]) == 0
    shown = capsys.readouterr().out
    assert shown.splitlines()[0] == printed.splitlines()[0]
    assert "made by: roledrake run" in shown and "drake 1.51.1" in shown
    assert "THF (N s)" in shown and "TJerk (m/s^2)" in shown
    # A folder written before the names carried units (and before
    # manifests) is refused, in one line naming the file.
    assert load(out).episodes[0].thf_integral > 0
    _write_before_units(out, summary=False)
    with pytest.raises(OldFormatError, match="episodes.csv.*'thf'"):
        load(out)
    _write_before_units(out, summary=True)
    with pytest.raises(OldFormatError, match="summary.json.*'thf_first"):
        load(out)
    assert main(["show", str(out)]) == 2
    refused = capsys.readouterr().err.strip().splitlines()
    assert len(refused) == 1 and "summary.json" in refused[0]
    assert "thf_first_mean" in refused[0]


def _write_before_units(out, summary: bool):
    """Renames episodes.csv's columns (and, with ``summary``, summary.json's
    keys) back to the names they had before they carried units, as in a
    folder of that time, which had no manifest."""
    (out / "manifest.json").unlink(missing_ok=True)
    back = {new: old for old, new in
            (("completion_time", "completion_time_s"),
             ("max_tracking_error", "max_tracking_error_m"),
             ("thf", "thf_tick_sum"), ("tjerk", "tjerk_tick_sum"),
             ("thf_integral", "thf_N_s"),
             ("tjerk_integral", "tjerk_m_s2"))}
    episodes = out / "episodes.csv"
    lines = episodes.read_text().splitlines(keepends=True)
    lines[0] = ",".join(back.get(name, name)
                        for name in lines[0].strip().split(",")) + "\n"
    episodes.write_text("".join(lines))
    if not summary:
        return
    data = json.loads((out / "summary.json").read_text())
    data = {key.replace("thf_N_s", "thf").replace("tjerk_m_s2", "tjerk")
            : value for key, value in data.items()}
    (out / "summary.json").write_text(json.dumps(data))


def test_version_names_roledrake_and_drake(capsys):
    with pytest.raises(SystemExit) as exit:
        main(["--version"])
    assert exit.value.code == 0
    assert capsys.readouterr().out.strip() == "roledrake 0.1.0 (drake 1.51.1)"


def test_python_m_roledrake_runs_the_command_inside_the_guard(capsys,
                                                              monkeypatch):
    # roledrake/__main__.py and roledrake/app/program.py, in this process: the
    # command line's answer and exit status, and a user's error as one
    # line with exit status 2.
    import runpy
    monkeypatch.setattr(sys, "argv", ["roledrake", "--version"])
    with pytest.raises(SystemExit) as exit:
        runpy.run_module("roledrake", run_name="__main__")
    assert exit.value.code == 0
    assert capsys.readouterr().out.startswith("roledrake 0.1.0 (drake ")
    monkeypatch.setattr(sys, "argv",
                        ["roledrake", "config", "--set", "metrics.w1=abc"])
    with pytest.raises(SystemExit) as exit:
        runpy.run_module("roledrake", run_name="__main__")
    assert exit.value.code == 2
    error = capsys.readouterr().err
    assert error.startswith("roledrake: error: ") and "metrics.w1" in error
    assert error.count("\n") == 1


@pytest.mark.slow
def test_load_and_evaluate_round_trip_bit_for_bit(tmp_path, capsys):
    # A learning run of the tiny reproduction, through the command line.
    plan = ex.Plan(ex.PRESETS["tiny"])
    cell = ex.Cell("one_dof", "nominal", 0)
    learn = plan.learn(cell)
    out = tmp_path / "run"
    assert main(["run", "--task", "one_dof", "--no-record", "--quiet",
                 "--out", str(out), *(f"--set={o}" for o in
                                      learn.overrides)]) == 0
    saved = load(out)
    assert dump_scenario(saved.scenario) == dump_scenario(learn.scenario)
    # The same run in a worker, as the reproduction makes it.
    reference = run_scenario(dump_scenario(learn.scenario),
                             keep_series=learn.scenario.episodes)
    np.testing.assert_array_equal(saved.q_table, reference.q_table)
    # Exactly, NaN equal to NaN.
    np.testing.assert_equal([r.summary() for r in saved.episodes],
                            reference.episodes)
    for number, series in saved.series.items():
        for name, values in reference.series[number - 1].items():
            np.testing.assert_allclose(series[name], values, rtol=1e-8,
                                       atol=1e-12)
    # The reproduction's greedy evaluation of that Q-table ...
    frozen = plan.frozen(cell)
    [expected] = run_sweep([frozen.scenario], workers=1,
                           q_tables=[reference.q_table])
    # ... is what `roledrake evaluate` gives on the run's seed.
    assert main(["evaluate", str(out), "--seeds", "0", "--episodes",
                 str(frozen.scenario.episodes), "--workers", "1"]) == 0
    assert "frozen policy" in capsys.readouterr().out
    rows = list(csv.DictReader(io.StringIO(
        (out / "evaluation.csv").read_text())))
    assert len(rows) == len(expected.episodes)
    for row, episode in zip(rows, expected.episodes):
        for name in ("thf", "tjerk", "thf_integral", "oes", "mean_alpha"):
            assert float(row[column(name)]) == episode[name], name
        assert row["status"] == episode["status"]


# More episodes than a run finishes before the signal lands, however
# slowly this test reads its output.
PLANNED = 100_000


@pytest.mark.slow
def test_ctrl_c_keeps_the_completed_episodes_marked_partial(tmp_path):
    out = tmp_path / "interrupted"
    process = subprocess.Popen(
        [sys.executable, "-m", "roledrake", *RUN, "--episodes", str(PLANNED),
         "--out", str(out)],
        stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    # Without --quiet, one line per episode; not a terminal: no bar.
    seen = []
    for line in process.stderr:
        seen.append(line)
        if sum(line.startswith("episode") for line in seen) == 2:
            process.send_signal(signal.SIGINT)
            break
    stderr = "".join(seen) + process.stderr.read()
    stdout = process.stdout.read()
    assert process.wait(timeout=120) == 2, stderr
    assert stderr.splitlines()[-1].startswith(
        "roledrake: error: interrupted (Ctrl-C); the "), stderr
    assert "\r" not in stderr and "it/s" not in stderr
    summary = json.loads((out / "summary.json").read_text())
    done = summary["episodes"]
    assert summary["partial"] is True and 2 <= done < PLANNED
    assert summary["episodes_planned"] == PLANNED
    assert f"PARTIAL: interrupted after {done} of {PLANNED}" in stdout
    assert len(load(out).episodes) == done
    # The episodes kept are those of an uninterrupted run that long.
    whole = tmp_path / "whole"
    assert main([*QUICK, "--episodes", str(done), "--out",
                 str(whole)]) == 0
    assert ((out / "episodes.csv").read_bytes()
            == (whole / "episodes.csv").read_bytes())
    np.testing.assert_array_equal(load(out).q_table, load(whole).q_table)
