"""The oracle (room to win) on a tiny budget: it picks the schedule and the
fixed role with the lowest training OES and scores both on held-out seeds;
a constant schedule runs as the fixed role; a rerun reads its result file
instead of running; the claims table gets its row."""

import json
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from roledrake import experiments as ex
from roledrake.experiments import oracle_cache
from roledrake.output import provenance
from roledrake.experiments.oracle import (coordinate_on_table,
                                          installations_left,
                                          oracle_installations)
from roledrake.experiments.stats import ratio_ci
from roledrake.sweep import CountingExecutor, pool_size

# 2.5 s: the 1-DOF panel reaches the approach phase, not the opening.
LIMIT = ["task.time_limit=2.5"]
# Installations of each finished job of the exhaustive fixture's search.
COUNTED = []


def _oracle(search, counted=None, on_reused=lambda path: None):
    size = ex.OracleSize(search, (0,), (100, 101), actions=(0.2, 0.4))
    with ThreadPoolExecutor(1) as pool:
        return ex.run_oracle("one_dof", size, pool if counted is None else
                             CountingExecutor(pool, counted.append), LIMIT,
                             on_reused)


# Its run makes the tests that use it slow (the fast tier never builds it).
@pytest.fixture(scope="module")
def exhaustive():
    return _oracle("exhaustive", COUNTED)


@pytest.mark.slow
def test_progress_counts_every_installation_the_oracle_runs(exhaustive):
    # Each schedule on the training seed, then the best fixed role and the
    # oracle on each held-out seed (one run when they are the same).
    tested = len({exhaustive.oracle, (exhaustive.best_fixed,) * 3})
    assert sum(COUNTED) == 8 + 2 * tested
    assert oracle_installations(exhaustive.size) == 8 + 2 * 2
    with ThreadPoolExecutor(3) as pool:
        assert pool_size(CountingExecutor(pool, print)) == 3


@pytest.mark.slow
def test_exhaustive_oracle_picks_the_lowest_training_oes(exhaustive):
    result = exhaustive
    assert len(result.train) == 8
    assert result.oracle == min(result.train, key=result.train.get)
    constants = {role: result.train[(role,) * 3] for role in (0.2, 0.4)}
    assert result.best_fixed == min(constants, key=constants.get)
    assert result.oracle_test.shape == result.fixed_test.shape == (2,)
    # The geometric mean of the paired ratios.
    assert result.ratio.mean == pytest.approx(np.exp(np.mean(np.log(
        result.oracle_test / result.fixed_test))))
    row, = ex.oracle_table([result])
    assert row["held-out units"] == 2
    assert row["oracle / best fixed"] == result.ratio.text()


@pytest.mark.slow
def test_a_rerun_reads_the_result_file_instead_of_running(exhaustive):
    counted, reused = [], []
    again = _oracle("exhaustive", counted, reused.append)
    assert sum(counted) == 0 and again.reused and again.run_time == 0
    assert installations_left("one_dof", again.size, LIMIT) == 0
    assert reused and reused[0].endswith(".json")
    assert again.train == exhaustive.train
    assert again.oracle == exhaustive.oracle
    np.testing.assert_array_equal(again.oracle_test, exhaustive.oracle_test)
    stored = json.loads(open(reused[0]).read())
    assert stored["oracle"] == list(exhaustive.oracle)


# Slow with the exhaustive fixture: it reads the result file that search
# wrote (plain == 0).
@pytest.mark.slow
def test_a_changed_scenario_or_code_makes_a_new_key(monkeypatch):
    size = ex.OracleSize("exhaustive", (0,), (100, 101), actions=(0.2, 0.4))
    plain = installations_left("one_dof", size, LIMIT)
    other = installations_left("one_dof", size, ["task.time_limit=2.0"])
    assert plain == 0 and other == oracle_installations(size)
    first = oracle_cache.key("search", 1)
    monkeypatch.setattr(oracle_cache, "code_fingerprint", lambda: "other")
    assert oracle_cache.key("search", 1) != first


def test_the_code_fingerprint_follows_every_source_file(tmp_path):
    (tmp_path / "systems").mkdir()
    source = tmp_path / "systems" / "law.py"
    source.write_text("GAIN = 1\n")
    (tmp_path / "notes.txt").write_text("not code")
    before = provenance.tree_digest(tmp_path, "drake 1")
    (tmp_path / "notes.txt").write_text("still not code")
    assert provenance.tree_digest(tmp_path, "drake 1") == before
    assert provenance.tree_digest(tmp_path, "drake 2") != before
    source.write_text("GAIN = 2\n")
    assert provenance.tree_digest(tmp_path, "drake 1") != before


def test_a_result_file_that_is_not_one_is_ignored(tmp_path, monkeypatch):
    monkeypatch.setenv("ROLEDRAKE_CACHE", str(tmp_path))
    size = ex.OracleSize("exhaustive", (0,), (100, 101), actions=(0.2, 0.4))
    assert installations_left("one_dof", size, LIMIT) == \
        oracle_installations(size)
    search = oracle_cache.key("x")
    oracle_cache.path(search).parent.mkdir(parents=True)
    oracle_cache.path(search).write_text("{\"train\": [")
    assert oracle_cache.read(search) is None


@pytest.mark.slow
def test_coordinate_descent_tries_fewer_and_never_worsens(exhaustive):
    descent = _oracle("coordinate")
    assert set(descent.train) < set(exhaustive.train)
    # Same runs, same bits, whichever search asked for them.
    for schedule, value in descent.train.items():
        assert value == exhaustive.train[schedule]
    assert descent.best_fixed == exhaustive.best_fixed
    assert descent.train[descent.oracle] <= descent.train[
        (descent.best_fixed,) * 3]
    # Run on the exhaustive table, the descent finds what it found running.
    assert coordinate_on_table(exhaustive) == descent.oracle


def test_a_constant_schedule_runs_as_the_fixed_role():
    assert ex.schedule_overrides((0.6, 0.6, 0.6)) == (
        "allocator.kind=fixed", "learning.fixed_role=0.6")
    assert ex.schedule_overrides((0.2, 0.4, 0.6)) == (
        "allocator.kind=schedule", "learning.schedule=[0.2,0.4,0.6]")


def test_held_out_seeds_must_differ_from_training_seeds():
    with pytest.raises(ValueError, match="oracle.test_seeds"):
        ex.OracleSize("exhaustive", (0, 1), (1, 2))
    with pytest.raises(ValueError, match="oracle.search"):
        ex.OracleSize("random", (0,), (1, 2))


def _result(oracle_test, fixed_test):
    size = ex.OracleSize("exhaustive", (0,), (1, 2, 3))
    return ex.OracleResult(
        task="one_dof", size=size,
        train={(0.4,) * 3: 1.0, (0.2, 0.4, 0.6): 0.9}, best_fixed=0.4,
        oracle=(0.2, 0.4, 0.6), fixed_test=np.array(fixed_test),
        oracle_test=np.array(oracle_test), compute_time=0.0)


@pytest.mark.parametrize("oracle, verdict", [
    ([90.0, 88.0, 91.0], "room to win"),
    ([101.0, 99.0, 100.5], "no room shown"),
    ([110.0, 112.0, 109.0], "oracle worse on held-out seeds"),
])
def test_oracle_verdict_follows_the_paired_interval(oracle, verdict):
    result = _result(oracle, [100.0, 100.0, 100.0])
    measured, said = ex.oracle_claim(result)
    assert said == verdict
    assert ratio_ci(oracle, [100.0] * 3).text(2) in measured


def test_roledrake_oracle_prints_and_writes_the_result_it_is_given(
        tmp_path, monkeypatch, capsys):
    # The command around a search (none is run): its table, its cost line
    # and the record in oracle.json.
    from roledrake.experiments import oracle_command as command
    result = _result([90.0, 88.0, 91.0], [100.0, 100.0, 100.0])
    monkeypatch.setattr(command, "installations_left", lambda *a: 0)
    monkeypatch.setattr(command, "run_oracle",
                        lambda *args, **kwargs: result)
    out = tmp_path / "oracle"
    assert command.oracle_command(["one_dof"], 1, out, "the command") == 0
    printed = capsys.readouterr().out
    assert ("one_dof: 2 schedules x 1 training units x 1 installations"
            in printed)
    assert "searched now" in printed
    assert result.ratio.text() in printed
    record, = json.loads((out / "oracle.json").read_text())
    assert record["oracle"] == [0.2, 0.4, 0.6]
    assert record["best_fixed"] == 0.4
    assert record["held_out_oes"] == {"best_fixed": [100.0] * 3,
                                      "oracle": [90.0, 88.0, 91.0]}
    assert "Written by `the command`." in (out / "oracle.md").read_text()


@pytest.mark.slow
def test_roledrake_oracle_writes_its_files_as_one_set(exhaustive, tmp_path,
                                                      monkeypatch, capsys):
    # Issue 26: oracle.json and oracle.md land as one set, with the
    # folder's manifest; Ctrl-C while they are written leaves the previous
    # pair whole (not a new oracle.json beside an old oracle.md).
    from roledrake.experiments import oracle_command as command
    from roledrake.output.io import MANIFEST, read_manifest
    monkeypatch.setattr(command, "installations_left", lambda *a: 0)
    monkeypatch.setattr(command, "run_oracle",
                        lambda *args, **kwargs: exhaustive)
    out = tmp_path / "oracle"
    assert command.oracle_command(["one_dof"], 1, out, "first") == 0
    assert set(read_manifest(out)) == {"oracle.json", "oracle.md"}
    before = {path.name: path.read_bytes() for path in out.iterdir()}
    assert set(before) == {"oracle.json", "oracle.md", MANIFEST}
    assert json.loads(before["oracle.json"])[0]["oracle"] == list(
        exhaustive.oracle)
    written, real = [], command.atomic_write_text

    def interrupted(path, text):
        if written:
            raise KeyboardInterrupt
        written.append(path)
        return real(path, text)

    monkeypatch.setattr(command, "atomic_write_text", interrupted)
    with pytest.raises(KeyboardInterrupt):
        command.oracle_command(["one_dof"], 1, out, "second")
    assert written   # one of the pair was written before Ctrl-C
    assert {path.name: path.read_bytes() for path in out.iterdir()} == before


@pytest.mark.slow
def test_roledrake_oracle_runs_then_reads_its_search_back(tmp_path,
                                                          monkeypatch,
                                                          capsys):
    from roledrake.app.cli import main
    from roledrake.experiments import oracle_command as command
    monkeypatch.setenv("ROLEDRAKE_CACHE", str(tmp_path / "cache"))
    monkeypatch.setitem(command.ORACLE, "one_dof", ex.OracleSize(
        "exhaustive", (0,), (100, 101), actions=(0.4,)))
    out = str(tmp_path / "oracle")
    assert main(["oracle", "--workers", "1", "--out", out]) == 0
    first = capsys.readouterr().out
    assert "1 schedules x 1 training units x 1 installations" in first
    assert "searched now" in first
    assert main(["oracle", "--workers", "1", "--out", out]) == 0
    again = capsys.readouterr().out
    assert "read back from its result file, this call's runs 0 s" in again
    table = [line for line in first.splitlines() if line.startswith("| 1-")]
    assert table and table == [line for line in again.splitlines()
                               if line.startswith("| 1-")]
