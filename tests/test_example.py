"""The guide's composition example (docs/guide/compose.md) runs and
produces sensible totals."""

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
    # THF and TJerk are the integrals, in their units.
    assert " N s, TJerk " in printed and " m/s^2, OES " in printed


def test_readme_composition_snippet_builds():
    """The guide's "Compose your own diagram" code builds as printed."""
    guide = (Path(__file__).parents[1] / "docs" / "guide" / "compose.md")
    section = guide.read_text().split("## Compose your own diagram", 1)[1]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    namespace = {}
    exec(compile(code, "compose.md", "exec"), namespace)
    assert namespace["diagram"].GetSystems()
