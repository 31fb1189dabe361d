"""Every error a user can make on the command line or in a config prints
one line naming the problem and exits with status 2, without a traceback."""

import subprocess
import sys

import pytest

from roledrake.app.cli import main

QUICK = ["--task", "one_dof", "--no-record", "--quiet", "--episodes", "1",
         "--set", "task.time_limit=0.1"]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    tmp_path = tmp_path_factory.mktemp("cli")
    (tmp_path / "syntax.yaml").write_text("learning:\n  discount: [1\n")
    (tmp_path / "typo.yaml").write_text("learning:\n  discont: 0.5\n")
    (tmp_path / "type.yaml").write_text("metrics:\n  w1: abc\n")
    (tmp_path / "a_file").write_text("not a folder\n")
    (tmp_path / "empty.ckpt").write_bytes(b"")
    assert main(["run", *QUICK, "--out", str(tmp_path / "done"),
                 "--checkpoint", str(tmp_path / "done.ckpt")]) == 0
    (tmp_path / "corrupt.ckpt").write_bytes(
        (tmp_path / "done.ckpt").read_bytes()[:200])
    return tmp_path


CASES = [
    (["run", "--set", "metrics.w1=2.0"], "metrics.w1"),
    (["run", "--set", "learning.actions=[0.05, 0.4]"], "learning.actions"),
    (["run", "--set", "nonsense"], "expected field=value"),
    (["run", "--episodes", "0"], "episodes"),
    (["run", "--episodes", "two"], "--episodes"),
    (["run", "--bogus"], "unrecognized arguments"),
    (["run", "--task", "moon"], "--task"),
    (["frobnicate"], "invalid choice"),
    (["config", "--config", "{d}/missing.yaml"], "does not exist"),
    (["config", "--config", "{d}"], "is a folder"),
    (["config", "--config", "{d}/syntax.yaml"], "line 2"),
    (["config", "--config", "{d}/typo.yaml"], "learning.discont"),
    (["config", "--config", "{d}/type.yaml"], "metrics.w1"),
    (["run", *QUICK, "--out", "{d}/a_file/out"], "output folder"),
    (["run", *QUICK, "--resume"], "--resume needs --checkpoint"),
    (["run", *QUICK, "--checkpoint", "{d}/missing.ckpt", "--resume"],
     "does not exist"),
    (["run", *QUICK, "--checkpoint", "{d}/corrupt.ckpt", "--resume"],
     "truncated"),
    (["run", *QUICK, "--checkpoint", "{d}/empty.ckpt", "--resume"],
     "is empty"),
    (["run", *QUICK, "--checkpoint", "{d}/a_file", "--resume"],
     "not a roledrake checkpoint"),
    (["run", *QUICK, "--checkpoint", "{d}/done.ckpt"], "exists"),
    (["run", *QUICK, "--checkpoint", "{d}/done.ckpt", "--resume"],
     "nothing to resume"),
    (["run", "--checkpoint", "{d}/done.ckpt", "--resume", "--episodes", "3",
      "--set", "learning.discount=0.5"], "resume mismatch: learning.discount"),
    (["run", "--checkpoint", "{d}/done.ckpt", "--resume", "--episodes", "3",
      "--task", "arm"], "resume mismatch"),
    (["run", *QUICK, "--checkpoint", "{d}/a_file/x.ckpt"],
     "checkpoint folder"),
]


@pytest.mark.parametrize("argv, problem", CASES,
                         ids=[f"{i}:{p}" for i, (_, p) in enumerate(CASES)])
def test_a_user_error_is_one_line_and_exit_2(files, capsys, argv, problem):
    argv = [arg.replace("{d}", str(files)) for arg in argv]
    assert main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("roledrake: error: ")
    assert problem in lines[0], lines[0]
    assert "Traceback" not in captured.err + captured.out


def test_a_corrupt_checkpoint_in_a_real_process(files):
    result = subprocess.run(
        [sys.executable, "-m", "roledrake", "run", *QUICK,
         "--checkpoint", str(files / "corrupt.ckpt"), "--resume"],
        capture_output=True, text=True)
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "truncated" in result.stderr
    assert "Traceback" not in result.stderr
