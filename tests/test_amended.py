"""The amended learner beside the literal one on claims 3 and 5: its runs
(the crisp cells' operators and seeds, the bench ablation's last entry),
its rows' verdicts on synthetic results, and a reduced reproduction that
prints them."""

import dataclasses
import re

import numpy as np
import pytest

from roledrake import experiments as ex
from roledrake.config import dump_scenario
from roledrake.experiments import plan as plan_module
from roledrake.experiments.bench import PAPER_ABLATION
from roledrake.experiments.claims import amended_label, amended_row
from roledrake.experiments.plan import AMENDED_OVERRIDES, study_cost
from roledrake.sweep import RunResult, worker_pool

LABEL = "amended: q_learning + smooth + 1 s horizon + delta"


def test_the_amended_learner_is_the_ablations_last_entry():
    assert plan_module.AMENDED_NAME == PAPER_ABLATION[-1][0]
    assert AMENDED_OVERRIDES is PAPER_ABLATION[-1][1]
    assert amended_label(3) == f"3 ({LABEL})"


@pytest.mark.parametrize("name", ["tiny", "default"])
def test_amended_runs_are_the_crisp_cells_with_every_change(name):
    plan = ex.Plan(ex.PRESETS[name])
    for task in plan.tasks():
        literal, amended = plan.cells(task), plan.amended_cells(task)
        assert [(c.task, c.variant, c.seed) for c in amended] == [
            (c.task, c.variant, c.seed) for c in literal]
        for cell, twin in zip(literal, amended):
            paper = plan.learn(cell).scenario
            changed = plan.learn(twin).scenario
            assert changed.seed == paper.seed
            assert changed.episodes == paper.episodes
            assert (paper.admittance.role_transition,
                    paper.learning.discount,
                    paper.learning.action_form) == ("step", 0.9, "absolute")
            assert (changed.admittance.role_transition,
                    changed.admittance.role_time_constant,
                    changed.learning.discount,
                    changed.learning.action_form) == (
                "first_order", 0.5, 0.99, "delta")
            assert plan.frozen(twin).scenario.learning.frozen
    assert not {cell.task for cell in plan.amended()} - set(plan.tasks())


def test_the_study_cost_counts_the_amended_runs(monkeypatch):
    plan = ex.Plan(ex.PRESETS["tiny"])
    amended = plan.amended()
    with_them = study_cost(plan)
    monkeypatch.setattr(ex.Plan, "amended", lambda self: [])
    without = study_cost(plan)
    added = sum(plan.learn(c).cost + plan.frozen(c).cost for c in amended)
    assert added > 0
    assert with_them == pytest.approx(without + added)


def _series(phases):
    """One 1-DOF installation's 100 Hz series whose alpha_1 holds the
    three phase values (start 0-0.5 s, low until 0.15 m of the entrance
    at 1.2 m, high after)."""
    time = np.arange(1, 301) * 0.01
    position = np.linspace(0.0, 1.2, time.size)[:, None]
    near = np.abs(position[:, 0] - 1.2) < 0.15
    alpha = np.where(time <= 0.5, phases[0],
                     np.where(near, phases[2], phases[1]))
    return {"time": time, "position": position, "alpha": alpha}


def _result(oes, phases=None):
    return RunResult(episodes=[{"oes": float(v)} for v in oes],
                     q_table=np.zeros(1), wall_time=0.0,
                     series=[] if phases is None else [_series(phases)])


def _study():
    """The tiny plan with synthetic results: the literal learner flat at
    the initial role and worse than every fixed role, the amended one
    rising, dropping, rising and better than every fixed role."""
    plan = ex.Plan(ex.PRESETS["tiny"])
    results = {}

    def put(spec, result):
        results[dump_scenario(spec.scenario)] = result

    for cell, twin in zip(plan.cells("one_dof"),
                          plan.amended_cells("one_dof")):
        shift = 0.01 * cell.seed
        put(plan.learn(cell), _result([9, 8, 7], (0.3, 0.4 + shift, 0.4)))
        put(plan.frozen(cell), _result([50.0 + cell.seed]))
        put(plan.learn(twin), _result(
            [9, 8, 7], (0.6 + shift, 0.2, 0.8 - shift)))
        put(plan.frozen(twin), _result([2.0 + 0.1 * cell.seed]))
        for role in ex.FIXED_ROLES:
            put(plan.fixed(cell, role), _result([10.0 + role + cell.seed]))
    return ex.Study(plan, results)


def test_amended_rows_decide_on_the_amended_runs():
    study = _study()
    plan = study.plan
    row_3, row_5 = (amended_row(study, claim, "one_dof") for claim in (3, 5))
    assert (row_3.claim, row_5.claim) == (f"3 ({LABEL})", f"5 ({LABEL})")
    assert (row_3.n, row_5.n, row_3.figure) == (2, 2, "")
    assert row_3.verdict.startswith("holds (rises at start: holds;")
    assert row_5.verdict == "holds"
    # The literal rows keep reading the literal runs.
    specs = [plan.learn(cell) for cell in plan.cells("one_dof")]
    assert ex.claim_3(study, specs)[1].startswith(
        "refuted (rises at start: refuted;")
    assert ex.claim_5(study, plan.cells("one_dof"),
                      "q_learning")[1].startswith("refuted (fixed better: alpha_1 in {0.1, 0.2, 0.4, 0.6, 0.8, 1})")
    # Claim 5's fixed roles are the literal cells' runs (step transitions):
    # the amended cells have none of their own.
    assert not any(re.search("role_transition", o)
                   for spec in plan.stage_one() for o in spec.overrides
                   if spec.scenario.allocator.kind == "fixed")


@pytest.mark.slow
def test_a_reduced_reproduction_prints_the_amended_rows():
    # The tiny preset's crisp part alone (no fuzzy learner, oracle or
    # sensitivity), on one worker.
    preset = dataclasses.replace(
        ex.PRESETS["tiny"], name="reduced", fuzzy_seeds={},
        w1_values=(0.0, 0.5), sensitivity=(), sensitivity_seeds=(),
        oracle={})
    with worker_pool(1) as pool:
        study = ex.run_study(preset, pool)
    plan = study.plan
    for cell in plan.amended():
        assert study[plan.frozen(cell)].episodes
    from roledrake.experiments.report import claims_markdown
    table = claims_markdown(ex.claims_table(study), preset, "test")
    verdict = r"(holds|refuted|inconclusive)[^|]*"
    for claim in (3, 5):
        assert re.search(rf"^\| {claim} \({re.escape(LABEL)}\) \| 1-DOF \| "
                         rf"crisp \| 2 \| [^|]+ \| [^|]+ \| {verdict} \|$",
                         table, flags=re.M), table
        # The paper's row is still there, once, on its figure.
        assert len(re.findall(rf"^\| {claim} \(fig\S+\.png\) \| 1-DOF \| "
                              r"crisp \| 2 \|", table, flags=re.M)) == 1
    assert "- amended: claims 3 and 5 of the amended learner" in table
