"""The README's composition example runs and produces sensible totals."""

import importlib.util
from pathlib import Path

EXAMPLE = Path(__file__).parents[1] / "scripts" / "compose_example.py"


def test_compose_example_runs(capsys):
    spec = importlib.util.spec_from_file_location("compose_example", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    module.main(duration=8.0)
    printed = capsys.readouterr().out
    assert "reached True" in printed
    assert "violations 0" in printed
