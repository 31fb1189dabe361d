"""Issue 26: nothing lost, nothing misread. A command's results land as
one set and no command removes a file it did not write; saved results,
policies and configs are checked when read, a bad one refused in one
line naming the file and what is wrong (exit status 2), and nothing is
written then; an allocator module that exits or raises anything is one
line naming allocator.kind, with the saved work kept."""

import hashlib
import io
import json
import zipfile

import numpy as np
import pytest

from roledrake.app.cli import main
from roledrake.output.io import MANIFEST, ResultFileError
from roledrake.output.results import load, read_summary

QUICK = ["--task", "one_dof", "--no-record", "--quiet", "--set",
         "task.time_limit=0.2"]


def _snapshot(folder):
    return {path.name: hashlib.sha256(path.read_bytes()).hexdigest()
            for path in sorted(folder.iterdir()) if path.is_file()}


def _one_line(capsys):
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
    assert lines[0].startswith("roledrake: error: ")
    return lines[0]


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """A run folder of 3 episodes, with series, and its evaluation."""
    out = tmp_path_factory.mktemp("run")
    assert main(["run", *QUICK, "--episodes", "3", "--series", "--out",
                 str(out)]) == 0
    assert main(["evaluate", str(out), "--seeds", "5", "--episodes", "1",
                 "--workers", "1"]) == 0
    return out


@pytest.fixture
def run(made, tmp_path):
    """A copy of the run folder to damage."""
    copy = tmp_path / "run"
    copy.mkdir()
    for path in made.iterdir():
        if path.is_file():
            (copy / path.name).write_bytes(path.read_bytes())
    return copy


def _unlisted(run):
    """The folder as an older roledrake left it, without a manifest: what
    is checked is then each file's content."""
    (run / MANIFEST).unlink()
    return run


def _policy(run, **changes):
    with np.load(run / "policy.npz", allow_pickle=False) as policy:
        arrays = {key: policy[key] for key in policy.files}
    arrays.update(changes)
    for key in [key for key, value in arrays.items() if value is None]:
        del arrays[key]
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    (run / "policy.npz").write_bytes(buffer.getvalue())


def test_the_run_folder_loads_and_lists_its_files(made):
    saved = load(made)
    assert len(saved.episodes) == 3 and saved.series
    assert sorted(json.loads((made / MANIFEST).read_text())["files"]) == [
        "episodes.csv", "evaluation.csv", "last_episode.csv",
        "last_episode.png", "learning_curve.png", "policy.npz",
        "scenario.yaml", "series.csv.gz", "summary.json"]


def test_a_file_changed_since_the_run_is_refused_naming_it(run):
    text = (run / "episodes.csv").read_text()
    (run / "episodes.csv").write_text(text.replace("time limit", "reached"))
    with pytest.raises(ResultFileError, match=r"episodes\.csv: differs"):
        load(run)


@pytest.mark.parametrize("damage, file, problem", [
    (lambda run: (run / "episodes.csv").write_bytes(
        (run / "episodes.csv").read_bytes()[:40]), "episodes.csv",
     "header"),
    (lambda run: (run / "episodes.csv").write_text(
        (run / "episodes.csv").read_text().splitlines()[0] + "\n"),
     "episodes.csv", "no episode rows"),
    (lambda run: (run / "episodes.csv").write_text("\n".join(
        (run / "episodes.csv").read_text().splitlines()[:-1]) + "\n"),
     "episodes.csv", "but summary.json says 3"),
    (lambda run: (run / "episodes.csv").write_text(
        (run / "episodes.csv").read_text().replace(",0,", ",x,", 1)),
     "episodes.csv", "row 1"),
    (lambda run: (run / "summary.json").write_text("[1, 2]"),
     "summary.json", "must hold a JSON object, not a list"),
    (lambda run: (run / "summary.json").write_text('{"episodes": 3'),
     "summary.json", "is not strict JSON"),
    (lambda run: (run / "summary.json").write_text(""),
     "summary.json", "is empty"),
    (lambda run: (run / "policy.npz").write_bytes(b""),
     "policy.npz", "is empty"),
    (lambda run: (run / "policy.npz").write_bytes(
        (run / "policy.npz").read_bytes()[:100]),
     "policy.npz", "is not an .npz archive"),
    (lambda run: _policy(run, q_table=None), "policy.npz",
     "lacks q_table"),
    (lambda run: _policy(run, q_table=np.full((625, 6), np.nan)),
     "policy.npz", "non-finite values"),
    (lambda run: _policy(run, q_table=np.zeros((624, 6))), "policy.npz",
     "q_table has shape [624, 6], not the [625, 6]"),
    (lambda run: _policy(run, q_table=np.array([object()], dtype=object)),
     "policy.npz", "pickled"),
    (lambda run: _policy(run, episodes_done=np.array(7)), "policy.npz",
     "episodes_done is 7"),
    (lambda run: _policy(run, allocator=np.array("fuzzy_q")), "policy.npz",
     "allocator 'fuzzy_q' is not scenario.yaml's allocator.kind "
     "'q_learning'"),
    (lambda run: (run / "series.csv.gz").write_bytes(
        (run / "series.csv.gz").read_bytes()[:50]),
     "series.csv.gz", "gzip"),
    (lambda run: (run / "scenario.yaml").write_text(""),
     "scenario.yaml", "is empty"),
])
def test_a_damaged_file_is_refused_naming_it(run, damage, file, problem):
    damage(_unlisted(run))
    with pytest.raises(ResultFileError) as error:
        load(run)
    line = str(error.value)
    assert line.startswith(str(run / file)) and problem in line, line
    assert "\n" not in line


def test_show_refuses_a_bad_summary_in_one_line(run, capsys):
    (_unlisted(run) / "summary.json").write_text("[]")
    assert main(["show", str(run)]) == 2
    line = _one_line(capsys)
    assert "summary.json: must hold a JSON object" in line
    assert "internal error" not in line


def test_show_of_a_summary_without_provenance_fields(run, capsys):
    summary = read_summary(run)
    summary["provenance"] = {"command": ["roledrake", "run"]}
    (_unlisted(run) / "summary.json").write_text(json.dumps(summary))
    assert main(["show", str(run)]) == 0
    assert "made by: roledrake run (roledrake ?" in capsys.readouterr().out


def test_evaluate_refuses_an_all_nan_policy_before_simulating(
        run, capsys, monkeypatch):
    _policy(_unlisted(run), q_table=np.full((625, 6), np.nan))
    before = _snapshot(run)

    def simulated(*args, **kwargs):
        raise AssertionError("evaluate simulated a refused policy")

    monkeypatch.setattr("roledrake.app.evaluate.evaluate", simulated)
    assert main(["evaluate", str(run), "--seeds", "1", "--workers",
                 "1"]) == 2
    line = _one_line(capsys)
    assert "policy.npz: q_table holds 3750 non-finite values" in line
    assert _snapshot(run) == before     # evaluation.csv kept as it was


def test_evaluate_refuses_an_out_folder_before_simulating(run, capsys,
                                                          monkeypatch):
    # Not reached.
    monkeypatch.setattr("roledrake.app.evaluate.evaluate", None)
    before = _snapshot(run)
    assert main(["evaluate", str(run), "--seeds", "1", "--out",
                 str(run)]) == 2
    line = _one_line(capsys)
    assert f"--out '{run}' is a folder" in line and ".roledrake" not in line
    assert _snapshot(run) == before


def test_a_policy_that_is_not_a_zip_is_refused_by_evaluate(run, capsys):
    with zipfile.ZipFile(_unlisted(run) / "policy.npz", "w") as archive:
        archive.writestr("q_table.npy", b"not an array")
    assert main(["evaluate", str(run), "--seeds", "1"]) == 2
    assert "policy.npz: lacks actions" in _one_line(capsys)


# Allocators that exit or raise anything, at import or in the factory.

EXITS = "import sys\nsys.exit(3)\n"
FACTORY = ("class Stop(BaseException):\n    pass\n\n\n"
           "def make(config, time_step):\n    raise {}\n")


@pytest.mark.parametrize("module, text, expected", [
    ("exits_on_import_26", EXITS,
     "cannot import 'exits_on_import_26' (SystemExit: sys.exit(3) was "
     "called)"),
    ("factory_exits_26", FACTORY.format("SystemExit('bye')"),
     "raised SystemExit: sys.exit('bye') was called"),
    ("factory_base_26", FACTORY.format("Stop('odd')"),
     "raised Stop: odd"),
    ("factory_error_26", FACTORY.format("ZeroDivisionError()"),
     "raised ZeroDivisionError"),
])
def test_an_allocator_that_exits_is_one_line_and_loses_nothing(
        made, tmp_path, monkeypatch, capsys, module, text, expected):
    (tmp_path / f"{module}.py").write_text(text)
    monkeypatch.syspath_prepend(str(tmp_path))
    before = _snapshot(made)
    status = main(["run", *QUICK, "--episodes", "1", "--out", str(made),
                   "--set", f"allocator.kind={module}:make"])
    assert status == 2
    line = _one_line(capsys)
    assert line.startswith("roledrake: error: allocator.kind: ")
    assert expected in line, line
    assert _snapshot(made) == before


def test_ctrl_c_in_an_allocator_factory_stops_the_command(tmp_path,
                                                          monkeypatch,
                                                          capsys):
    (tmp_path / "factory_interrupt_26.py").write_text(
        FACTORY.format("KeyboardInterrupt()"))
    monkeypatch.syspath_prepend(str(tmp_path))
    assert main(["run", *QUICK, "--episodes", "1", "--out",
                 str(tmp_path / "out"), "--set",
                 "allocator.kind=factory_interrupt_26:make"]) == 2
    assert "interrupted (Ctrl-C)" in _one_line(capsys)


# Empty configs are refused (docs/guide/reliability.md, "Bad configuration").

@pytest.mark.parametrize("text", ["", "# only a comment\n", "\n\n"])
def test_an_empty_config_is_refused_in_one_line(tmp_path, capsys, text):
    path = tmp_path / "empty.yaml"
    path.write_text(text)
    assert main(["config", "--config", str(path)]) == 2
    line = _one_line(capsys)
    assert f"{path}: has no settings" in line


def test_dev_null_as_a_config_is_refused(capsys):
    assert main(["run", *QUICK, "--config", "/dev/null"]) == 2
    assert "/dev/null: has no settings" in _one_line(capsys)


def test_an_empty_mapping_means_the_defaults(tmp_path, capsys):
    assert main(["config"]) == 0
    default = capsys.readouterr().out
    (tmp_path / "defaults.yaml").write_text("{}\n")
    assert main(["config", "--config", str(tmp_path / "defaults.yaml")]) == 0
    assert capsys.readouterr().out == default


# A bench interrupted while it writes its files leaves the previous bench
# whole (issue 26: leaderboard.md and times.csv were the new run's, the 11
# other files the old run's).

@pytest.mark.slow
def test_an_interrupted_bench_write_keeps_the_previous_bench(
        tmp_path, monkeypatch, capsys):
    out = tmp_path / "bench"
    out.mkdir()
    (out / "notes.txt").write_text("the user's\n")
    bench = ["bench", "--preset", "tiny", "--workers", "1", "--out",
             str(out)]
    assert main(bench) == 0
    capsys.readouterr()
    before = _snapshot(out)
    assert {"runs.csv", "leaderboard.md", "times.csv", MANIFEST,
            "notes.txt"} <= set(before)
    import roledrake.experiments.bench_figures as figures
    real = figures.plot_columns

    def interrupted(runs, board, label, folder):
        real(runs, board, label, folder)    # the figures are written ...
        raise KeyboardInterrupt             # ... and Ctrl-C comes

    monkeypatch.setattr(figures, "plot_columns", interrupted)
    assert main([*bench, "--set", "operator.noise_coefficient=0.2"]) == 2
    assert "interrupted (Ctrl-C)" in _one_line(capsys)
    assert _snapshot(out) == before
    assert [path.name for path in out.iterdir()
            if path.name.startswith(".")] == []
