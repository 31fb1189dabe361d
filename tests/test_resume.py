"""A run killed after some episodes and resumed from its checkpoint gives
bit for bit the results of an uninterrupted run."""

import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from roledrake.app.checkpoint import CheckpointError, load_checkpoint
from roledrake.app.cli import main

# Runs killed and resumed in processes of their own.
pytestmark = pytest.mark.slow

RUN = ["run", "--task", "one_dof", "--no-record", "--quiet",
       "--set", "task.time_limit=0.4", "--set", "learning.period=0.002"]
EPISODES = 5


def _run(tmp_path, name, *extra):
    out = tmp_path / name
    assert main([*RUN, "--out", str(out), *extra]) == 0
    return out


def test_a_killed_run_resumes_bit_for_bit(tmp_path):
    whole = _run(tmp_path, "whole", "--episodes", str(EPISODES),
                 "--checkpoint", str(tmp_path / "whole.ckpt"))
    checkpoint = tmp_path / "killed.ckpt"
    process = subprocess.Popen(
        [sys.executable, "-m", "roledrake", *RUN, "--episodes",
         str(EPISODES), "--checkpoint", str(checkpoint), "--out",
         str(tmp_path / "killed")], stderr=subprocess.DEVNULL)
    done = 0
    deadline = time.monotonic() + 120
    while done < 2 and time.monotonic() < deadline:
        time.sleep(0.02)
        try:
            done = load_checkpoint(checkpoint).episodes_done
        except CheckpointError:
            continue   # not written yet
    process.send_signal(signal.SIGKILL)
    process.wait()
    stopped = load_checkpoint(checkpoint).episodes_done
    assert 2 <= stopped < EPISODES, stopped
    resumed = _run(tmp_path, "resumed", "--checkpoint", str(checkpoint),
                   "--resume")
    assert ((resumed / "episodes.csv").read_bytes()
            == (whole / "episodes.csv").read_bytes())
    assert ((resumed / "last_episode.csv").read_bytes()
            == (whole / "last_episode.csv").read_bytes())
    final = load_checkpoint(checkpoint)
    reference = load_checkpoint(tmp_path / "whole.ckpt")
    assert final.episodes_done == EPISODES
    np.testing.assert_array_equal(final.q_table, reference.q_table)
    np.testing.assert_equal(final.results, reference.results)
    print(f"\nresumed after episode {stopped} of {EPISODES}: identical")


def test_resume_can_extend_a_finished_run(tmp_path):
    checkpoint = str(tmp_path / "run.ckpt")
    _run(tmp_path, "first", "--episodes", "2", "--checkpoint", checkpoint)
    longer = _run(tmp_path, "longer", "--episodes", "3", "--checkpoint",
                  checkpoint, "--resume")
    reference = _run(tmp_path, "reference", "--episodes", "3")
    assert ((longer / "episodes.csv").read_bytes()
            == (reference / "episodes.csv").read_bytes())
