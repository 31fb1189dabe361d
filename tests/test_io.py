import os

import pytest

from roledrake.io import atomic_write_bytes, atomic_write_text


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
