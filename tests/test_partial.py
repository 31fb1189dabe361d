"""Interrupts keep work: a bench, a reproduction and an evaluation stopped
by Ctrl-C or SIGTERM keep their completed runs in a partial folder, and
``--resume`` continues from them to the uninterrupted run's files."""

import collections
import dataclasses
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from roledrake import partial
from roledrake.app.cli import main
from roledrake.experiments import PRESETS
from roledrake.experiments.report import reproduce
from roledrake.output.io import MANIFEST
from roledrake.partial import PARTIAL, PartialStore

QUICK = ["--task", "one_dof", "--no-record", "--quiet", "--set",
         "task.time_limit=0.4", "--set", "learning.period=0.002"]
# The bench's files that depend on the machine: the measured run times,
# and the page's line of the command and its wall time.
TIMED = ("times.csv",)


def _count_puts(monkeypatch, units=None, signum=signal.SIGINT):
    """The identities of the runs kept from now on (a list that grows);
    with ``units``, ``signum`` is sent to this process once that many
    are kept."""
    kept = []
    put = PartialStore.put

    def counted(store, identity, value):
        kept.append(identity)
        put(store, identity, value)
        if len(store) == units:
            os.kill(os.getpid(), signum)

    monkeypatch.setattr(PartialStore, "put", counted)
    return kept


def _one_line(capsys) -> str:
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1, lines
    return lines[0]


def _units(folder):
    return json.loads((folder / PARTIAL / MANIFEST).read_text())["files"]


def _kept(folder):
    """The identities of the runs kept in ``folder``'s partial folder."""
    return [name[:-len(".npz")] for name in _units(folder)]


def _check_resumed(every, stopped, made):
    """The interrupted command kept some of the uninterrupted one's runs
    (identities), and its resume made only others: none ran twice (an
    oracle's runs may not run again at all: a search that ended is read
    back from its result file)."""
    assert 0 < len(stopped) < len(every)
    assert set(stopped) | set(made) <= set(every)
    assert not set(stopped) & set(made)
    # Two entries of a bench can be the same run (an oracle schedule of
    # one role is that fixed role): the resume runs none more often than
    # the whole command did.
    assert made and not collections.Counter(made) - collections.Counter(
        every)


def _files(folder):
    """Every file of an output folder with its bytes, the machine-
    dependent ones and lines aside."""
    found = {}
    for path in sorted(folder.iterdir()):
        if path.is_file() and path.name not in TIMED + (MANIFEST,):
            data = path.read_bytes()
            if path.name == "leaderboard.md":
                data = b"\n".join(line for line in data.split(b"\n")
                                  if b"wall time" not in line
                                  and not line.startswith(b"Written by"))
            found[path.name] = data
    return found


def _whole(tmp_path, monkeypatch, capsys, command, made):
    """Runs ``command`` (a function of its output folder, returning its
    exit status) uninterrupted into tmp_path/whole, with a cache of its
    own; the identities of the runs it kept and its files, which hold
    ``made``."""
    monkeypatch.setenv("ROLEDRAKE_CACHE", str(tmp_path / "cache-whole"))
    every = _count_puts(monkeypatch)
    assert command(tmp_path / "whole") == 0
    monkeypatch.undo()
    whole = _files(tmp_path / "whole")
    assert made <= set(whole)
    capsys.readouterr()
    return every, whole


@pytest.mark.slow
def test_an_interrupted_bench_resumes_to_the_uninterrupted_files(
        tmp_path, monkeypatch, capsys):
    bench = ["bench", "--preset", "tiny", "--workers", "2"]
    every, whole = _whole(
        tmp_path, monkeypatch, capsys,
        lambda folder: main([*bench, "--out", str(folder)]),
        {"runs.csv", "leaderboard.csv", "bench_oes.png"})

    # A cache of its own, so that the oracle's search runs (and is
    # interrupted) too.
    monkeypatch.setenv("ROLEDRAKE_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "stopped"
    _count_puts(monkeypatch, 4)
    assert main([*bench, "--out", str(out)]) == 2
    line = _one_line(capsys)
    stopped = _kept(out)
    kept = len(stopped)
    assert line == ("roledrake: error: interrupted (Ctrl-C); the "
                    f"{kept} runs completed are kept in "
                    f"{out / PARTIAL}, marked partial; continue "
                    f"with: roledrake {' '.join(bench)} --out {out} "
                    f"--resume"), line
    assert not (out / "runs.csv").exists()
    # A fresh bench would throw the runs away: refused.
    monkeypatch.undo()
    monkeypatch.setenv("ROLEDRAKE_CACHE", str(tmp_path / "cache"))
    assert main([*bench, "--out", str(out)]) == 2
    assert "continue it with --resume" in _one_line(capsys)

    made = _count_puts(monkeypatch)
    assert main([*bench, "--out", str(out), "--resume"]) == 0
    assert _files(out) == whole
    assert not (out / PARTIAL).exists()
    _check_resumed(every, stopped, made)
    print(f"\nbench: {kept} of {len(every)} runs kept, {len(made)} made "
          f"on resume; the resumed files equal the uninterrupted ones")


@pytest.mark.slow
def test_a_resume_of_another_configuration_is_refused(tmp_path,
                                                      monkeypatch, capsys):
    out = tmp_path / "bench"
    _count_puts(monkeypatch, 1)
    bench = ["bench", "--preset", "tiny", "--workers", "1", "--out",
             str(out)]
    assert main(bench) == 2
    capsys.readouterr()
    before = _units(out)
    assert main([*bench, "--set", "operator.noise_coefficient=0.2",
                 "--resume"]) == 2
    assert _one_line(capsys) == (
        f"roledrake: error: resume mismatch: {str(out / PARTIAL)!r} holds "
        f"a bench with set [], not ['operator.noise_coefficient=0.2']")
    assert main(["reproduce", "--preset", "tiny", "--out", str(out),
                 "--resume"]) == 2
    assert "holds an interrupted bench, not reproduce" in _one_line(capsys)
    assert main(["bench", "--preset", "tiny", "--out", str(tmp_path / "x"),
                 "--resume"]) == 2
    assert "nothing to resume" in _one_line(capsys)
    assert _units(out) == before


# Smaller than tiny, with a unit of every kind it has (crisp and fuzzy
# learning runs, weights, a sensitivity setting, the oracle): one seed,
# two weights, 0.6 s installations.
REDUCED = dataclasses.replace(
    PRESETS["tiny"], name="reduced", seeds={"one_dof": (0,)},
    w1_values=(0.0, 1.0), sensitivity_seeds=(0,), time_limit=0.6)


@pytest.mark.slow
def test_an_interrupted_reproduction_resumes_to_the_uninterrupted_files(
        tmp_path, monkeypatch, capsys):
    preset = REDUCED
    command = f"roledrake reproduce --preset {preset.name}"
    every, whole = _whole(
        tmp_path, monkeypatch, capsys,
        lambda folder: reproduce(preset, 2, folder, command),
        {"runs.csv", "claims.md", "fig08_oes.png"})

    monkeypatch.setenv("ROLEDRAKE_CACHE", str(tmp_path / "cache"))
    out = tmp_path / "stopped"
    _count_puts(monkeypatch, 6, signal.SIGTERM)
    from roledrake.guard import guarded
    argv = ["roledrake", "reproduce", "--out", str(out)]
    assert guarded(lambda: reproduce(preset, 2, out, command,
                                     argv=argv)) == 2
    line = _one_line(capsys)
    assert line.startswith("roledrake: error: terminated (SIGTERM); the ")
    assert line.endswith(f"continue with: roledrake reproduce --out {out} "
                         f"--resume")
    stopped = _kept(out)
    kept = len(stopped)
    assert [path.name for path in out.iterdir()] == [PARTIAL]

    made = _count_puts(monkeypatch)
    assert reproduce(preset, 2, out, command, resume=True) == 0
    assert _files(out) == whole
    assert ((out / MANIFEST).read_bytes()
            == (tmp_path / "whole" / MANIFEST).read_bytes())
    assert not (out / PARTIAL).exists()
    _check_resumed(every, stopped, made)
    print(f"\nreproduce {preset.name}: {kept} runs kept, {len(made)} made "
          f"on resume; the resumed files equal the uninterrupted ones")


@pytest.fixture
def run_folder(tmp_path):
    out = tmp_path / "run"
    assert main(["run", *QUICK, "--episodes", "2", "--out", str(out)]) == 0
    return out


@pytest.mark.slow
def test_an_interrupted_evaluation_keeps_its_seeds(run_folder, tmp_path,
                                                   monkeypatch, capsys):
    evaluate = ["evaluate", str(run_folder), "--seeds", "5", "6", "7", "8",
                "--episodes", "1", "--workers", "1"]
    assert main([*evaluate, "--out", str(tmp_path / "whole.csv")]) == 0
    capsys.readouterr()
    _count_puts(monkeypatch, 2)
    assert main(evaluate) == 2
    line = _one_line(capsys)
    folder = run_folder / "evaluation.partial"
    assert f"kept in {folder}, marked partial" in line
    assert not (run_folder / "evaluation.csv").exists()
    kept = len(json.loads((folder / MANIFEST).read_text())["files"])
    assert 2 <= kept < 4
    (folder / "notes.txt").write_text("the user's\n")
    monkeypatch.undo()
    made = _count_puts(monkeypatch)
    assert main([*evaluate, "--resume"]) == 0
    assert len(made) == 4 - kept
    assert ((run_folder / "evaluation.csv").read_bytes()
            == (tmp_path / "whole.csv").read_bytes())
    # Only what its manifest lists is removed: the user's file stays.
    assert [path.name for path in folder.iterdir()] == ["notes.txt"]
    # The run folder loads with its evaluation listed.
    from roledrake.output.results import load
    load(run_folder)


@pytest.mark.slow
def test_a_terminated_evaluation_process_keeps_its_seeds(run_folder):
    """SIGTERM to a real process: one line, status 2, the seeds done
    kept."""
    folder = run_folder / "evaluation.partial"
    process = subprocess.Popen(
        [sys.executable, "-m", "roledrake", "evaluate", str(run_folder),
         "--seeds", *map(str, range(12)), "--episodes", "2", "--workers",
         "1"], stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while not (folder / MANIFEST).exists() and time.monotonic() < deadline:
        time.sleep(0.02)
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "terminated (SIGTERM); the " in lines[0], err
    assert lines[0].endswith(" --resume")
    assert len(json.loads((folder / MANIFEST).read_text())["files"]) >= 1


def test_a_kept_unit_reads_back_bit_for_bit():
    from roledrake.experiments.bench import TimedRun
    from roledrake.output.results import RunResult
    value = TimedRun(RunResult(
        episodes=[{"oes": 0.1 + 0.2, "reached": True, "ticks": 3,
                   "status": "time limit", "nan": float("nan"),
                   "scalar": np.float64(1 / 3)}],
        q_table=np.arange(6.0).reshape(2, 3),
        series=[{"alpha": np.linspace(0, 1, 7)}], wall_time=1.5,
        learning_log=[{"signals": np.ones((2, 4), np.float32)}]), 0.25)
    back = partial.decode_unit(partial.encode_unit(value))
    episode = back.result.episodes[0]
    assert episode["oes"] == 0.1 + 0.2 and np.isnan(episode["nan"])
    assert type(episode["scalar"]) is np.float64
    assert episode["scalar"] == 1 / 3 and episode["reached"] is True
    np.testing.assert_array_equal(back.result.q_table, value.result.q_table)
    assert back.result.learning_log[0]["signals"].dtype == np.float32
    assert back.cpu_time == 0.25
    args = ("yaml", 5, np.zeros(3), False)
    same = partial.unit_identity(print, args, {})
    assert same == partial.unit_identity(print, args, {})
    assert same != partial.unit_identity(
        print, ("yaml", 5, np.zeros(3, np.float32), False), {})
    assert partial.unit_identity(print, (object(),), {}) is None
