"""A bad allocator configuration stops `roledrake bench` and `roledrake run`
before anything runs: one line naming allocator.kind, exit status 2."""

from pathlib import Path

import pytest

from roledrake.app.cli import main

BROKEN = Path(__file__).parent / "data" / "allocators"
CASES = [
    ("qlearn", "must be one of"),
    ("broken_allocators:raises", "raised RuntimeError: no gain given"),
    ("broken_allocators:no_alpha", "has no output port 'alpha'"),
    ("broken_allocators:unknown_input", "declares input 'force', not a loop "
                                    "signal"),
    ("broken_allocators:too_firm", "gives alpha = 1.5 outside [0.1, 1]"),
]


@pytest.fixture
def factories(monkeypatch):
    """The broken allocators of tests/data/allocators on sys.path."""
    monkeypatch.syspath_prepend(str(BROKEN))


def _one_line(capsys) -> str:
    [line] = capsys.readouterr().err.strip().splitlines()
    return line


@pytest.mark.parametrize("kind, message", CASES)
def test_the_bench_refuses_a_bad_allocator_in_one_line(
        factories, tmp_path, capsys, kind, message):
    status = main(["bench", "--preset", "tiny", "--allocator", kind,
                   "--out", str(tmp_path / "bench")])
    assert status == 2
    line = _one_line(capsys)
    assert line.startswith("roledrake: error: allocator.kind: ")
    assert message in line
    assert not (tmp_path / "bench" / "runs.csv").exists()


@pytest.mark.parametrize("kind, message", CASES)
def test_run_refuses_a_bad_allocator_in_one_line(factories, tmp_path,
                                                 capsys, kind, message):
    status = main(["run", "--task", "one_dof", "--episodes", "1",
                   "--no-record", "--quiet", "--out", str(tmp_path / "run"),
                   "--set", "task.time_limit=0.5", "--set",
                   f"allocator.kind={kind}"])
    assert status == 2
    line = _one_line(capsys)
    assert line.startswith("roledrake: error: allocator.kind: ")
    assert message in line


def test_timings_without_estimate_is_refused(tmp_path, capsys):
    assert main(["bench", "--timings", str(tmp_path / "times.csv"),
                 "--out", str(tmp_path)]) == 2
    assert _one_line(capsys).endswith("--timings needs --estimate")


def test_a_times_file_that_is_not_one_is_refused(tmp_path, capsys):
    table = tmp_path / "times.csv"
    table.write_text("allocator,phase\nfixed 0.4,score\n")
    assert main(["bench", "--estimate", "--timings", str(table), "--out",
                 str(tmp_path)]) == 2
    assert "--timings" in _one_line(capsys)
