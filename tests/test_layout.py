"""The package's layout holds: at most 12 modules at the top level, and
every import points down the wings (docs/reference/model.md, "Code layout
and layers"), function-level imports included."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "roledrake"

# What each part of the package must never import.
NEVER = {
    "config": ("app", "output", "experiments", "systems", "station",
               "diagram", "runner"),
    "station": ("app", "output", "experiments", "systems", "diagram",
                "runner"),
    "systems": ("app", "output", "experiments", "diagram", "runner"),
    "output": ("app", "experiments", "diagram", "runner", "sweep",
               "partial", "gym"),
    "diagram": ("app", "experiments", "runner"),
    "runner": ("app", "experiments"),
    "sweep": ("app", "experiments"),
    "partial": ("app", "experiments"),
    "gym": ("app", "experiments"),
    "experiments": ("app",),
}


def _part(path: Path) -> str:
    """The part of the package ``path`` belongs to: its folder under
    roledrake/, or its module name at the top level."""
    relative = path.relative_to(PACKAGE)
    return relative.parts[0] if len(relative.parts) > 1 else relative.stem


def _imported_parts(path: Path):
    """The parts of roledrake that ``path`` imports, anywhere in it."""
    for node in ast.walk(ast.parse(path.read_text())):
        names = ([alias.name for alias in node.names]
                 if isinstance(node, ast.Import) else
                 [node.module or ""] if isinstance(node, ast.ImportFrom)
                 else [])
        for name in names:
            parts = name.split(".")
            if parts[0] == "roledrake" and len(parts) > 1:
                yield parts[1]


def test_at_most_twelve_modules_at_the_top_level():
    modules = sorted(path.name for path in PACKAGE.glob("*.py"))
    assert len(modules) <= 12, modules


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*.py")),
                         ids=lambda path: str(path.relative_to(PACKAGE)))
def test_imports_point_down(path):
    never = NEVER.get(_part(path), ())
    upward = sorted(set(_imported_parts(path)) & set(never))
    assert not upward, f"{path.relative_to(PACKAGE)} imports {upward}"
