"""The soak harness (benchmarks/soak.py) counts episodes, failures and
memory."""

import re
import subprocess
import sys
from pathlib import Path

SOAK = Path(__file__).resolve().parent.parent / "benchmarks" / "soak.py"


def soak(*arguments):
    return subprocess.run([sys.executable, str(SOAK), *arguments],
                          capture_output=True, text=True, timeout=120)


def test_soak_runs_consecutive_episodes_and_reports_memory():
    completed = soak("--episodes", "12", "--time-limit", "0.05")
    assert completed.returncode == 0, completed.stderr
    assert ("12 episodes of one_dof (time limit 0.05 s) in one process; "
            "0 failures; statuses {'time limit': 12}") in completed.stdout
    before, start, end, growth = map(float, re.search(
        r"RSS ([\d.]+) MB before the build, ([\d.]+) MB after episode 1, "
        r"([\d.]+) MB after episode 12: growth ([+-][\d.]+) MB",
        completed.stdout).groups())
    assert 10 < before <= start
    assert abs(growth - (end - start)) <= 0.11   # printed to 0.1 MB
    # A line every max(1, episodes // 10) episodes.
    assert completed.stderr.count("RSS") == 12


def test_a_failing_episode_is_counted_and_fails_the_command():
    completed = soak("--episodes", "2", "--time-limit", "0.3",
                     "--set", "admittance.max_force=0.5",
                     "--set", "admittance.max_saturation_time=0.05")
    assert completed.returncode == 1
    assert "2 failures" in completed.stdout
    assert completed.stdout.count("'diverged: admittance at its limits") == 2
