"""Every figure under docs/ is made by scripts/regenerate_figures.py:
the manifest it writes (docs/images/manifest.json) names each figure and
its command, and the quick matplotlib figures regenerated now match the
committed ones (so they are those of the current code)."""

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest
from matplotlib.image import imread

ROOT = Path(__file__).parents[1]
DOCS = ROOT / "docs"
SCRIPT = ROOT / "scripts" / "regenerate_figures.py"


def _script():
    spec = importlib.util.spec_from_file_location("regenerate_figures",
                                                  SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _manifest():
    return json.loads((DOCS / "images" / "manifest.json").read_text())


def test_every_docs_image_is_in_the_manifest_with_its_command():
    manifest = _manifest()
    images = {path.relative_to(DOCS).as_posix()
              for path in DOCS.glob("**/*.png")}
    assert images - set(manifest) == set(), "made by no listed command"
    assert set(manifest) - images == set(), "listed but missing"
    commands = {entry.command for entry in _script().ENTRIES}
    for name, made in manifest.items():
        assert made["command"] in commands, name
        assert made["made_at"], name


# The entries drawn by matplotlib from seeded runs: regenerated, they
# match the committed pixels unless the code's figures changed.
COMPARED = ("one_dof_run",)


@pytest.mark.slow
def test_the_quick_figures_regenerate_as_committed(tmp_path):
    script = _script()
    entries = [entry for entry in script.ENTRIES if entry.name in COMPARED]
    assert all(entry.quick for entry in entries)
    script.regenerate(entries, tmp_path, workers=2)
    for entry in entries:
        for name in entry.figures:
            made, committed = imread(tmp_path / name), imread(DOCS / name)
            assert made.shape == committed.shape, name
            difference = float(np.abs(made - committed).mean())
            assert difference < 1e-3, (name, difference)
