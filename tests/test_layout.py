"""The package's layout holds: at most 12 modules at the top level, every
import points down the wings (docs/reference/model.md, "Code layout and
layers"), and no modules import each other in a circle; function-level
imports count too."""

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


def _module(path: Path) -> str:
    """The dotted name of the module at ``path``."""
    parts = ("roledrake", *path.relative_to(PACKAGE).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module(path): path for path in PACKAGE.rglob("*.py")}


def _part(path: Path) -> str:
    """The part of the package ``path`` belongs to: its folder under
    roledrake/, or its module name at the top level."""
    relative = path.relative_to(PACKAGE)
    return relative.parts[0] if len(relative.parts) > 1 else relative.stem


def _imported_modules(path: Path):
    """The roledrake modules that ``path`` imports, anywhere in it, by
    dotted name (``from package import module`` names the module)."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module] + [f"{node.module}.{alias.name}"
                                     for alias in node.names]
        else:
            continue
        for name in names:
            if name.split(".")[0] == "roledrake" and name in MODULES:
                yield name


def _imported_parts(path: Path):
    """The parts of roledrake that ``path`` imports, anywhere in it."""
    for name in _imported_modules(path):
        parts = name.split(".")
        if len(parts) > 1:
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


def test_no_modules_import_each_other_in_a_circle():
    graph = {name: set(_imported_modules(path)) - {name}
             for name, path in MODULES.items()}
    # A package imports what it re-exports; its modules importing the
    # package's other modules through it is not a circle of theirs.
    for name in graph:
        graph[name] = {other for other in graph[name]
                       if not name.startswith(other + ".")}
    done, circles = set(), []

    def visit(name, trail):
        if name in trail:
            circles.append(trail[trail.index(name):] + [name])
            return
        if name in done:
            return
        for other in sorted(graph[name]):
            visit(other, trail + [name])
        done.add(name)

    for name in sorted(graph):
        visit(name, [])
    assert not circles, circles[0]
