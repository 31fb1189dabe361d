"""Signals at start-up and mid-run, each of which must end in one line on
stderr (interrupted or terminated), exit status 2 and no traceback, with
the checkpoint written before kept."""

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from roledrake.app.checkpoint import load_checkpoint
from roledrake.app.cli import main

QUICK = ["--task", "one_dof", "--no-record", "--quiet", "--episodes", "1",
         "--set", "task.time_limit=0.1"]


@pytest.fixture(scope="module")
def d(tmp_path_factory):
    """A folder with a run's checkpoint (done.ckpt)."""
    d = tmp_path_factory.mktemp("signals")
    assert main(["run", *QUICK, "--out", str(d / "out"),
                 "--checkpoint", str(d / "done.ckpt")]) == 0
    return d


def _start(d, *argv):
    return subprocess.Popen(
        [sys.executable, "-m", "roledrake", *argv],
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        cwd=d)


def _wait_for_library(process, name, timeout=60.0):
    """Waits until ``process`` has mapped a shared library whose path holds
    ``name``: a point of start-up that does not depend on the machine's
    speed (a fixed delay can land inside Python's own initialisation,
    which no program can guard)."""
    maps = Path(f"/proc/{process.pid}/maps")
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if name in maps.read_text():
            return
        time.sleep(0.002)
    raise AssertionError(f"{name} was never loaded")


@pytest.mark.slow
@pytest.mark.parametrize("moment", ["numpy", "libdrake", 0.35, 0.5])
def test_ctrl_c_during_start_up_is_one_line(d, moment):
    """Ctrl-C while the imports run (numpy, then Drake's library loading)
    and shortly after."""
    process = _start(d, "run", *QUICK, "--out", str(d / "startup"))
    if isinstance(moment, str):
        _wait_for_library(process, moment)
    else:
        _wait_for_library(process, "numpy")
        time.sleep(moment)
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=60)
    _check_signal(process.returncode, err, "interrupted", d)


@pytest.mark.slow
@pytest.mark.parametrize("signum, word", [(signal.SIGTERM, "terminated"),
                                          (signal.SIGINT, "interrupted")])
def test_a_signal_mid_run_is_one_line_and_keeps_the_checkpoint(
        d, signum, word):
    checkpoint = d / f"signal{int(signum)}.ckpt"
    process = _start(d, "run", *QUICK, "--episodes", "40", "--checkpoint",
                     str(checkpoint), "--out", str(d / f"s{int(signum)}"))
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        time.sleep(0.05)
        try:
            if load_checkpoint(checkpoint).episodes_done >= 1:
                break
        except Exception:
            continue   # not written yet
    process.send_signal(signum)
    _, err = process.communicate(timeout=60)
    _check_signal(process.returncode, err, word, d)
    done = load_checkpoint(checkpoint).episodes_done
    assert 1 <= done < 40


def _children(pid):
    """The pids of the processes whose parent is ``pid``."""
    children = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue   # ended meanwhile
        if int(fields[1]) == pid:
            children.append(int(stat.parent.name))
    return children


@pytest.mark.slow
def test_sigterm_stops_a_reproductions_running_workers(d):
    """The default reproduction's first runs take minutes; SIGTERM mid-run
    cancels what has not started and kills the running workers instead of
    waiting for them (it waited 200 s before)."""
    process = _start(d, "reproduce", "--workers", "2", "--out",
                     str(d / "reproduction"))
    deadline = time.monotonic() + 120
    workers = []
    while len(workers) < 2 and time.monotonic() < deadline:
        time.sleep(0.1)
        workers = _children(process.pid)
    assert len(workers) == 2, workers
    time.sleep(1.0)   # the workers are running their first runs
    sent = time.monotonic()
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=60)
    _check_signal(process.returncode, err, "terminated", d)
    # A hang guard, not a speed target: the runs under way last minutes.
    assert time.monotonic() - sent < 30
    for pid in workers:
        assert not Path(f"/proc/{pid}").exists() or "Z" in Path(
            f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]


def _check_signal(code, err, word, d):
    lines = err.strip().splitlines()
    ok = (code == 2 and len(lines) == 1 and word in lines[0]
          and "Traceback" not in err)
    assert ok, (code, err[-2000:])
    load_checkpoint(d / "done.ckpt")
