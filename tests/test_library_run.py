"""``roledrake.run``, the library's run use case, as the README shows it:
it writes the run folder ``roledrake run`` writes, byte for byte."""

import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).parents[1] / "README.md"


@pytest.mark.slow
def test_the_readme_run_example_writes_what_the_command_writes(
        tmp_path, monkeypatch, capsys):
    text = README.read_text().split("`roledrake.run` is the same", 1)[1]
    code = re.search(r"```python\n(.*?)```", text, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in printed[:3]] == ["0", "1", "2"]
    assert printed[3].startswith(str(Path("my-run") / "episodes.csv"))
    subprocess.run([sys.executable, "-m", "roledrake", "run", "--task",
                    "one_dof", "--episodes", "3", "--quiet", "--out",
                    "cli-run"], check=True, capture_output=True)
    for name in ("episodes.csv", "policy.npz", "scenario.yaml"):
        assert (tmp_path / "my-run" / name).read_bytes() == (
            tmp_path / "cli-run" / name).read_bytes(), name
