import os

import pytest

from roledrake.output.io import atomic_write_bytes, atomic_write_text


def test_atomic_write_replaces_whole_and_leaves_no_temporaries(tmp_path):
    path = tmp_path / "sub" / "out.txt"
    atomic_write_text(path, "first")
    atomic_write_text(path, "second")
    assert path.read_text() == "second"
    assert os.listdir(path.parent) == ["out.txt"]
    assert path.stat().st_mode & 0o777 == 0o666 & ~_umask()


def test_failed_write_keeps_the_old_file(tmp_path):
    path = tmp_path / "out.txt"
    atomic_write_text(path, "good")
    with pytest.raises(TypeError):
        atomic_write_bytes(path, "not bytes")   # fails while writing
    assert path.read_text() == "good"
    assert os.listdir(tmp_path) == ["out.txt"]


def _umask():
    mask = os.umask(0)
    os.umask(mask)
    return mask


# ResultSet (issue 26): a set of files replaces the previous set whole, or
# not at all, and removes only files its manifest lists.

import json  # noqa: E402
from pathlib import Path  # noqa: E402
import signal  # noqa: E402

from roledrake.output.io import (  # noqa: E402
                                 MANIFEST, ResultFileError, ResultSet, check_listed, read_manifest)


def _write_set(folder, files, add=False):
    result_set = ResultSet(folder, add=add)
    with result_set as staging:
        for name, text in files.items():
            atomic_write_text(staging / name, text)
    return result_set


def _contents(folder):
    return {path.name: path.read_text() for path in sorted(folder.iterdir())}


def test_a_set_lands_whole_with_its_manifest(tmp_path):
    result_set = _write_set(tmp_path, {"a.csv": "1\n", "b.md": "two\n"})
    assert sorted(result_set.written) == ["a.csv", "b.md"]
    assert sorted(os.listdir(tmp_path)) == ["a.csv", "b.md", MANIFEST]
    listed = read_manifest(tmp_path)
    assert sorted(listed) == ["a.csv", "b.md"]
    assert listed["a.csv"]["bytes"] == 2
    assert check_listed(tmp_path, "a.csv", listed)
    assert not check_listed(tmp_path, "notes.txt", listed)


def test_a_failure_inside_the_block_leaves_the_previous_set(tmp_path):
    _write_set(tmp_path, {"a.csv": "old a\n", "b.md": "old b\n"})
    before = _contents(tmp_path)
    with pytest.raises(RuntimeError):
        with ResultSet(tmp_path) as staging:
            atomic_write_text(staging / "a.csv", "new a\n")
            raise RuntimeError("failed half-way")
    assert _contents(tmp_path) == before     # no staging folder left


def test_ctrl_c_inside_the_block_leaves_the_previous_set(tmp_path):
    _write_set(tmp_path, {"a.csv": "old a\n"})
    before = _contents(tmp_path)
    with pytest.raises(KeyboardInterrupt):
        with ResultSet(tmp_path) as staging:
            atomic_write_text(staging / "a.csv", "new a\n")
            raise KeyboardInterrupt
    assert _contents(tmp_path) == before


def test_a_failed_rename_in_the_commit_puts_the_previous_files_back(
        tmp_path, monkeypatch):
    _write_set(tmp_path, {"a.csv": "old a\n", "b.md": "old b\n",
                          "c.txt": "old c\n"})
    before = _contents(tmp_path)
    real, calls = os.replace, []

    def failing(source, target):
        calls.append(target)
        # Three writes into the staging folder, then the commit's renames:
        # a.csv aside and in, b.md aside, then b.md in fails.
        if len(calls) == 7:
            raise OSError(5, "Input/output error", str(source))
        return real(source, target)

    monkeypatch.setattr("roledrake.output.io.os.replace", failing)
    with pytest.raises(OSError) as error:
        _write_set(tmp_path, {"a.csv": "new a\n", "b.md": "new b\n",
                              "c.txt": "new c\n"})
    monkeypatch.undo()
    assert calls[4] == tmp_path / "a.csv" and len(calls) > 7
    assert _contents(tmp_path) == before
    # The error names the file in the folder, not the staging copy.
    assert error.value.filename == str(tmp_path / "b.md")


def test_a_failed_manifest_write_puts_the_previous_files_back(
        tmp_path, monkeypatch):
    _write_set(tmp_path, {"a.csv": "old a\n"})
    before = _contents(tmp_path)

    def full(*args):
        raise OSError(28, "No space left on device", str(tmp_path / MANIFEST))

    monkeypatch.setattr("roledrake.output.io.atomic_write_text", full)
    with pytest.raises(OSError):
        with ResultSet(tmp_path) as staging:
            atomic_write_bytes(staging / "a.csv", b"new a\n")
            atomic_write_bytes(staging / "new.csv", b"new\n")
    monkeypatch.undo()
    assert _contents(tmp_path) == before


def test_a_signal_during_the_commit_waits_for_it(tmp_path, monkeypatch):
    _write_set(tmp_path, {"a.csv": "old a\n", "b.md": "old b\n"})
    real = os.replace

    def interrupted(source, target):
        if Path(target) == tmp_path / "a.csv":   # the commit's first
            signal.raise_signal(signal.SIGINT)   # Ctrl-C mid-commit
        return real(source, target)

    monkeypatch.setattr("roledrake.output.io.os.replace", interrupted)
    # Python's own Ctrl-C handler, whatever an earlier test left in place.
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):   # raised once it is done
            _write_set(tmp_path, {"a.csv": "new a\n", "b.md": "new b\n"})
    finally:
        signal.signal(signal.SIGINT, before)
    monkeypatch.undo()
    assert _contents(tmp_path) == {"a.csv": "new a\n", "b.md": "new b\n",
                                   MANIFEST: (tmp_path / MANIFEST).read_text()}
    assert sorted(read_manifest(tmp_path)) == ["a.csv", "b.md"]


def test_only_files_the_manifest_lists_are_removed(tmp_path):
    (tmp_path / "notes.txt").write_text("the user's\n")
    _write_set(tmp_path, {"a.csv": "1\n", "series.gz": "s\n",
                          "edited.md": "e\n"})
    (tmp_path / "edited.md").write_text("changed by the user\n")
    result_set = _write_set(tmp_path, {"a.csv": "2\n"})
    # series.gz was written by the earlier set and is not in this one;
    # edited.md changed since; notes.txt was never listed.
    assert [path.name for path in result_set.removed] == ["series.gz"]
    assert sorted(os.listdir(tmp_path)) == ["a.csv", "edited.md", MANIFEST,
                                            "notes.txt"]
    assert sorted(read_manifest(tmp_path)) == ["a.csv"]


def test_a_folder_without_a_manifest_loses_nothing(tmp_path):
    # Files from before manifests, or the user's: never removed.
    for name in ("recording.html", "evaluation.csv"):
        (tmp_path / name).write_text("not roledrake's\n")
    result_set = _write_set(tmp_path, {"episodes.csv": "1\n"})
    assert result_set.removed == []
    assert (tmp_path / "recording.html").read_text() == "not roledrake's\n"


def test_adding_keeps_the_set_listed(tmp_path):
    _write_set(tmp_path, {"a.csv": "1\n", "b.md": "b\n"})
    result_set = _write_set(tmp_path, {"evaluation.csv": "e\n"}, add=True)
    assert result_set.removed == []
    assert sorted(read_manifest(tmp_path)) == ["a.csv", "b.md",
                                               "evaluation.csv"]


def test_a_file_differing_from_its_manifest_is_refused(tmp_path):
    _write_set(tmp_path, {"a.csv": "1\n"})
    (tmp_path / "a.csv").write_text("2\n")   # a mixture, or an edit
    with pytest.raises(ResultFileError, match=r"a\.csv: differs from"):
        check_listed(tmp_path, "a.csv", read_manifest(tmp_path))


@pytest.mark.parametrize("text, problem", [
    ("", "is not JSON"), ("[1]", "not a roledrake manifest"),
    ('{"format": 1}', "no 'files' mapping"),
    ('{"format": 1, "files": {"../x": {"bytes": 1, "sha256": "0"}}}',
     "entry '../x'")])
def test_a_bad_manifest_is_refused_naming_it(tmp_path, text, problem):
    (tmp_path / MANIFEST).write_text(text)
    with pytest.raises(ResultFileError, match=problem) as error:
        read_manifest(tmp_path)
    assert str(error.value).startswith(str(tmp_path / MANIFEST))
    # and a set written over it removes nothing it cannot vouch for
    (tmp_path / "old.csv").write_text("old\n")
    assert _write_set(tmp_path, {"a.csv": "1\n"}).removed == []
    assert (tmp_path / "old.csv").is_file()
    assert json.loads((tmp_path / MANIFEST).read_text())["format"] == 1
