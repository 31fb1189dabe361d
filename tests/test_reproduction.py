"""The reproduction: verdict rules on synthetic results, and the tiny
preset end to end through ``roledrake reproduce`` (every figure, CSV and
the claims table)."""

import csv
import io
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from roledrake import experiments as ex
from roledrake.config import dump_scenario
from roledrake.experiments.report import REPORT_FILES
from roledrake.output.io import MANIFEST, ResultSet
from roledrake.sweep import RunResult

ROOT = Path(__file__).resolve().parents[1]


def _result(**per_episode):
    count = len(next(iter(per_episode.values())))
    episodes = [{name: float(values[i]) for name, values in
                 per_episode.items()} for i in range(count)]
    return RunResult(episodes=episodes, q_table=np.zeros(1), series=[],
                     wall_time=0.0)


def _study(curve_of_seed, fixed_oes, learned_oes):
    """A study of the tiny plan with synthetic figures in place of runs."""
    plan = ex.Plan(ex.PRESETS["tiny"])
    results = {}
    for cell in plan.cells("one_dof"):
        oes = curve_of_seed(cell.seed)
        results[dump_scenario(plan.learn(cell).scenario)] = _result(oes=oes)
        results[dump_scenario(plan.frozen(cell).scenario)] = _result(
            oes=[learned_oes(cell.seed)])
        for role in ex.FIXED_ROLES:
            results[dump_scenario(plan.fixed(cell, role).scenario)] = \
                _result(oes=[fixed_oes(role, cell.seed)])
    return plan, ex.Study(plan, results)


def _claims_1_and_5(curve_of_seed, fixed_oes, learned_oes):
    plan, study = _study(curve_of_seed, fixed_oes, learned_oes)
    specs = [plan.learn(cell) for cell in plan.cells("one_dof")]
    return (ex.claim_1(study, specs)[1],
            ex.claim_5(study, plan.cells("one_dof"), "q_learning")[1])


def test_verdicts_follow_the_numbers():
    # Tiny preset: 3 episodes; first window 1, last window 3, plateau 1-3.
    # Both runs drop by 50, so the interval of the drop has zero width.
    flat_after_fall = {0: [100.0, 50.0, 50.0], 1: [120.0, 69.0, 70.0]}
    claim_1, claim_5 = _claims_1_and_5(
        lambda seed: flat_after_fall[seed],
        lambda role, seed: 10.0 + role + seed, lambda seed: 5.0 + seed)
    assert claim_1 == "inconclusive (falls: holds; levels off: inconclusive)"
    assert claim_5 == "holds"


def test_verdicts_when_learning_is_worse():
    claim_1, claim_5 = _claims_1_and_5(
        lambda seed: [50.0, 60.0 + seed, 70.0],
        lambda role, seed: 10.0 + role + 0.1 * seed,
        lambda seed: 20.0 + seed)
    assert claim_1.startswith("refuted (falls: refuted")
    assert claim_5.startswith("refuted (fixed better: alpha_1 in {0.1, 0.2")


# Its run makes the tests that use it slow (the fast tier never builds it).
@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduction")
    (out / "notes.txt").write_text("the user's own file")
    completed = subprocess.run(
        [sys.executable, "-m", "roledrake", "reproduce", "--preset",
         "tiny", "--workers", "2", "--out", str(out)],
        # A hang guard, not a speed target: the tiny preset is documented
        # at under a minute on idle cores and took 3-7 min on a loaded
        # 2-core machine.
        capture_output=True, text=True, timeout=1200, cwd=ROOT)
    assert completed.returncode == 0, completed.stderr[-2000:]
    return out, completed.stdout


@pytest.mark.slow
def test_tiny_reproduction_writes_every_figure(tiny_run):
    out, _ = tiny_run
    for stem in ("fig08_oes", "fig08_thf", "fig08_tjerk",
                 "fig09_completion_time", "fig10_alpha",
                 "fig11_force", "fig12_fixed_vs_learned", "fig13_weights"):
        assert (out / f"{stem}.png").stat().st_size > 10_000
        lines = (out / f"{stem}.csv").read_text().splitlines()
        assert len(lines) > 1
    # Per run and tidy: one row per run and episode, units in the header;
    # the sensitivity numbers as numbers.
    runs = list(csv.DictReader(io.StringIO((out / "runs.csv").read_text())))
    assert {"thf_N_s", "tjerk_m_s2", "completion_time_s", "overshoot_m",
            "time_outside_s", "settling_time_s"} <= set(runs[0])
    plan = ex.Plan(ex.PRESETS["tiny"])
    distinct = {dump_scenario(spec.scenario): spec.scenario.episodes
                for spec in [*plan.stage_one(),
                             *(frozen for frozen, _ in plan.stage_two())]}
    assert len(runs) == sum(distinct.values())
    sensitivity = list(csv.DictReader(io.StringIO(
        (out / "sensitivity.csv").read_text())))
    assert {row["claim"] for row in sensitivity} == {"1", "5"}
    for row in sensitivity:
        float(row["mean"]), float(row["ci_low"])   # numbers, not prose


@pytest.mark.slow
def test_tiny_reproduction_writes_every_report_file_and_keeps_others(
        tiny_run):
    out, stdout = tiny_run
    # The tiny preset writes every file a report can hold (it has a
    # sensitivity part), so REPORT_FILES names what is really written.
    assert sorted(path.name for path in out.iterdir()) == sorted(
        [*REPORT_FILES, MANIFEST, "notes.txt"])
    assert "removed from an earlier reproduction" not in stdout


def test_a_reproduction_removes_only_what_an_earlier_one_wrote(tmp_path):
    with ResultSet(tmp_path) as staging:    # an earlier reproduction
        for name in ("claims.md", "sensitivity.md"):
            (staging / name).write_text("earlier")
    (tmp_path / "notes.txt").write_text("the user's")
    result_set = ResultSet(tmp_path)
    with result_set as staging:
        (staging / "claims.md").write_text("now")
    assert result_set.removed == [tmp_path / "sensitivity.md"]
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "claims.md", MANIFEST, "notes.txt"]


@pytest.mark.slow
def test_tiny_claims_table_has_all_six_claims(tiny_run):
    out, stdout = tiny_run
    table = (out / "claims.md").read_text()
    assert table in stdout
    claims = set(re.findall(r"^\| (\d) \(fig", table, flags=re.M))
    assert claims == {"1", "2", "3", "4", "5", "6"}
    rows = re.findall(r"^\| \d \(fig.*\| ([^|]+) \|$", table, flags=re.M)
    assert len(rows) >= 6
    assert all(v.startswith(("holds", "refuted", "inconclusive"))
               for v in rows)
    # The fuzzy allocator is compared on claims 1 and 5.
    assert re.search(r"^\| 1 \(fig08_oes.png\) \| 1-DOF \| fuzzy", table,
                     flags=re.M)
    assert re.search(r"^\| 5 \(fig12\S* \| 1-DOF \| fuzzy", table,
                     flags=re.M)
    # The amended learner's claims 3 and 5, labelled, beside the paper's
    # rows (which stay on the literal learner's figures).
    for claim in (3, 5):
        assert re.search(rf"^\| {claim} \(amended: q_learning \+ smooth "
                         r"\+ 1 s horizon \+ delta\) \| 1-DOF \| crisp \| "
                         r"2 \|.*\| (holds|refuted|inconclusive)[^|]* \|$",
                         table, flags=re.M)
        assert re.search(rf"^\| {claim} \(fig\S+\.png\) \| 1-DOF \| crisp "
                         r"\| 2 \|", table, flags=re.M)
    # The room-to-win reference (the preset's oracle) has its own row.
    assert re.search(r"^\| oracle \(reference\) \| 1-DOF \| phase "
                     r"schedule \| 2 \|.*\| (room to win|no room shown|"
                     r"oracle worse on held-out seeds) \|$", table,
                     flags=re.M)
    assert re.search(r"total \d+ s", stdout)
    assert "roledrake reproduce --preset tiny" in table
    # The "while learning" trace is of the study's own learning run: one
    # row per traced cell with its rates, and no rerun's compute group.
    traced = re.findall(r"^\| 1-DOF \| crisp \| nominal, 0 \| (.*) \|$",
                        table, flags=re.M)
    assert len(traced) == 1
    for cell in traced[0].split(" | "):
        first, last = (float(v) for v in cell.split(" / "))
        assert 0.0 <= first <= 1.0 and 0.0 <= last <= 1.0
    assert "learning traces" not in stdout



def test_sensitivity_settings_the_validator_refuses_are_not_run():
    plan = ex.Plan(ex.PRESETS["sensitivity"])
    assert "admittance.mass" in plan.refusal(("M_d", 0))
    assert plan.refusal(("M_d", 1)) is None
    run_extras = {cell.extra for _, cells in plan.claim5_groups()
                  for cell in cells}
    assert ex.SENSITIVITY["M_d"][1] in run_extras
    assert ex.SENSITIVITY["M_d"][0] not in run_extras
