"""Checkpoints: every corruption refused, the previous file survives a kill
mid-write. Print the figures with ``python -m pytest -s
tests/test_checkpoint.py``."""

import hashlib
import os
import signal
import struct
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

from roledrake.app.checkpoint import (CheckpointError, RunState, decode,
                                      encode, load_checkpoint,
                                      save_checkpoint)
from roledrake.config import dump_scenario, load_scenario, q_table_shape
from roledrake.systems.fuzzy import FEATURE_NAMES


def _summary(episode, oes):
    """A saved result entry (every field of EpisodeResult.summary())."""
    return {"episode": episode, "thf": 1.5, "tjerk": 2.5, "oes": oes,
            "completion_time": float("nan"), "reached": True,
            "violations": 0, "mean_alpha": 0.4, "ticks": 100,
            "max_tracking_error": 0.001, "status": "reached",
            "oscillation_index": 0.25, "thf_integral": 0.0015,
            "tjerk_integral": 0.0025, "overshoot": 0.003,
            "time_outside": 0.0, "settling_time": 0.0}


def _state(episodes=2, sets=2, seed=0):
    scenario = load_scenario(task="one_dof", overrides=[
        f"fuzzy.sets_per_signal={sets}", f"seed={seed}"])
    rng = np.random.default_rng(seed)
    results = [_summary(k, float(rng.normal())) for k in range(episodes)]
    return scenario, RunState(scenario, episodes, results,
                              rng.normal(size=q_table_shape(scenario)))


def _same(a, b):
    assert a.scenario == b.scenario
    assert a.episodes_done == b.episodes_done
    np.testing.assert_equal(a.results, b.results)
    np.testing.assert_array_equal(a.q_table, b.q_table)


def test_round_trip_is_exact(tmp_path):
    scenario, state = _state()
    path = save_checkpoint(tmp_path / "run.ckpt", state)
    _same(load_checkpoint(path, scenario), state)
    assert os.listdir(tmp_path) == ["run.ckpt"]


def test_every_truncation_and_bit_flip_is_refused():
    _, state = _state()
    data = encode(state)
    rng = np.random.default_rng(1)
    tried = 0
    for length in range(len(data)):
        with pytest.raises(CheckpointError):
            decode(data[:length])
        tried += 1
    for index in range(len(data)):
        flipped = bytearray(data)
        flipped[index] ^= 1 << int(rng.integers(8))
        with pytest.raises(CheckpointError):
            decode(bytes(flipped))
        tried += 1
    for extra in (b"\0", b"x" * 100):
        with pytest.raises(CheckpointError, match="past its end"):
            decode(data + extra)
        tried += 1
    print(f"\ncheckpoint corruptions tried: {tried} (every truncation and "
          f"one bit flip per byte of a {len(data)}-byte file, 2 "
          f"extensions), all refused")


def _resealed(data, version):
    """``data`` with another format version and a valid checksum."""
    body = bytearray(data[:-32])
    struct.pack_into("<I", body, 8, version)
    return bytes(body) + hashlib.sha256(body).digest()


@pytest.mark.parametrize("data, problem", [
    (b"", "is empty"),
    (b"\x89PNG\r\n\x1a\n" + b"\0" * 100, "not a roledrake checkpoint"),
    (b"RDCKPT\r\n\x01", "truncated"),
])
def test_foreign_and_empty_files_are_named(data, problem):
    with pytest.raises(CheckpointError, match=problem):
        decode(data)


def test_wrong_version_and_wrong_shape_are_named(tmp_path):
    scenario, state = _state()
    with pytest.raises(CheckpointError, match="format version 2"):
        decode(_resealed(encode(state), 2))
    path = save_checkpoint(tmp_path / "run.ckpt", state)
    other = load_scenario(task="one_dof",
                          overrides=["fuzzy.sets_per_signal=3"])
    with pytest.raises(CheckpointError, match=r"shape \[16, 6\].*\[81, 6\]"):
        load_checkpoint(path, other)
    bad = RunState(state.scenario, 2, state.results, np.zeros((16, 5)))
    with pytest.raises(CheckpointError, match="its scenario's"):
        decode(encode(bad))
    with pytest.raises(CheckpointError, match="non-finite"):
        decode(encode(RunState(state.scenario, 2, state.results,
                               np.full((16, 6), np.nan))))
    with pytest.raises(CheckpointError, match="does not exist"):
        load_checkpoint(tmp_path / "missing.ckpt")
    with pytest.raises(CheckpointError, match="is not a file"):
        load_checkpoint(tmp_path)


# Writes alternately two large checkpoints (about 7 MB) forever.
_WRITER = textwrap.dedent("""
    import sys
    import numpy as np
    from roledrake.app.checkpoint import RunState, encode
    from roledrake.config import load_scenario_text
    from roledrake.output.io import atomic_write_bytes
    path, scenario = sys.argv[1], load_scenario_text(open(sys.argv[2]).read())
    blobs = []
    for done in (30000, 30001):
        results = [{"episode": k, "thf": 1.0, "tjerk": 1.0, "oes": 1.0 * k,
                    "completion_time": 1.0, "reached": True,
                    "violations": 0, "mean_alpha": 0.4, "ticks": 1,
                    "max_tracking_error": 0.0, "status": "reached",
                    "oscillation_index": 0.0, "thf_integral": 0.001,
                    "tjerk_integral": 0.001, "overshoot": 0.0,
                    "time_outside": 0.0, "settling_time": 0.0}
                   for k in range(done)]
        blobs.append(encode(RunState(scenario, done, results,
                                     np.full((625, 6), float(done)))))
    print("ready", flush=True)
    while True:
        for blob in blobs:
            atomic_write_bytes(path, blob)
""")


@pytest.mark.slow
def test_the_previous_checkpoint_survives_kills_mid_write(tmp_path):
    scenario = load_scenario(task="one_dof")
    yaml_file = tmp_path / "scenario.yaml"
    scenario.episodes = 30001
    yaml_file.write_text(dump_scenario(scenario))
    path = tmp_path / "run.ckpt"
    good = RunState(scenario, 0, [], np.zeros((625, 6)))
    save_checkpoint(path, good)
    rng = np.random.default_rng(0)
    kills = mid_write = 0
    while kills < 8 and not (kills >= 4 and mid_write >= 3):
        writer = subprocess.Popen(
            [sys.executable, "-c", _WRITER, str(path), str(yaml_file)],
            stdout=subprocess.PIPE, text=True)
        assert writer.stdout.readline().strip() == "ready"
        time.sleep(float(rng.uniform(0.05, 0.4)))
        temporaries = [name for name in os.listdir(tmp_path)
                       if name.startswith(".run.ckpt.")]
        writer.send_signal(signal.SIGKILL)
        writer.wait()
        writer.stdout.close()
        kills += 1
        left = [name for name in os.listdir(tmp_path)
                if name.startswith(".run.ckpt.")]
        mid_write += bool(left)
        state = load_checkpoint(path, scenario)   # whole, checksum good
        assert state.episodes_done in (0, 30000, 30001)
        assert np.all(state.q_table == state.episodes_done)
        for name in left + temporaries:
            if (tmp_path / name).exists():
                os.unlink(tmp_path / name)
    print(f"\nkills survived: {kills} of {kills} ({mid_write} while a "
          f"temporary file was being written)")
    assert mid_write >= 1


def test_q_table_shape_counts_every_fuzzy_signal():
    scenario, _ = _state(sets=3)
    assert q_table_shape(scenario) == (3 ** len(FEATURE_NAMES),
                                       len(scenario.learning.actions))
