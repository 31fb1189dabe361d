"""The paper's method, ablated (docs/guide/allocators.md): the bench's rows
and the table built from a hand-made bench output."""

import pytest

from roledrake.config import load_scenario
from roledrake.experiments.ablation import (BEGIN, END, ROWS,
                                            ablation_table, replace_section,
                                            unit_oes)
from roledrake.experiments.bench import (BENCH_PRESETS, PAPER_ABLATION,
                                         entries)
from roledrake.experiments.stats import ratio_ci


def test_the_ablation_rows_are_cumulative_learners_on_the_board():
    board = entries(BENCH_PRESETS["default"])
    previous = board["q_learning"].overrides
    for name, _ in PAPER_ABLATION:
        entry = board[name]
        assert entry.learns
        assert entry.overrides[:len(previous)] == previous
        assert len(entry.overrides) > len(previous)
        previous = entry.overrides
        load_scenario(task="one_dof", overrides=list(entry.overrides))
    last = load_scenario(task="one_dof", overrides=list(previous))
    assert last.learning.discount == 0.99
    assert last.learning.action_form == "delta"
    assert last.admittance.role_transition == "first_order"
    assert "q_learning + smooth" not in entries(BENCH_PRESETS["tiny"])


def _hand_made():
    """Two units; each row's OES per episode; the best fixed is 0.4."""
    oes = {"fixed 0.4": [4, 4, 2, 2], ROWS[0]: [8, 8, 4, 4],
           ROWS[1]: [4, 4, 4, 4], ROWS[2]: [2, 6, 1, 1],
           ROWS[3]: [2, 2, 1, 1]}
    runs = ["allocator,operator,seed,episode,oes"]
    board = ["allocator,quantity,mean,ci_low,ci_high,n"]
    for name, values in oes.items():
        for index, value in enumerate(values):
            runs.append(f"{name},op-{index // 2},100,{index % 2 + 1},{value}")
        ratio = 1.0 if name == "fixed 0.4" else 1.5
        board.append(f"{name},oes,{sum(values) / 4},1.0,9.0,2")
        board.append(f"{name},ratio_to_best_fixed,{ratio},"
                     f"{ratio if ratio == 1 else 0.5},"
                     f"{ratio if ratio == 1 else 3.0},2")
    return "\n".join(runs) + "\n", "\n".join(board) + "\n"


def test_the_ablation_table_from_a_hand_made_bench():
    runs, board = _hand_made()
    units = unit_oes(runs)
    assert units[ROWS[2]] == {("op-0", "100"): 4.0, ("op-1", "100"): 1.0}
    table = ablation_table(runs, board)
    lines = table.splitlines()
    assert "2 held-out units" in lines[0] and "fixed 0.4" in lines[0]
    rows = {line.split(" | ")[0][2:]: line.split(" | ")
            for line in lines if line.startswith("| q_learning")}
    assert list(rows) == list(ROWS)
    assert rows[ROWS[0]][2] == "6.00 [1.00, 9.00]"
    assert rows[ROWS[0]][3] == "1.50 [0.50, 3.00]"
    assert rows[ROWS[0]][4] == "- |"
    # Paired per unit: smooth / literal = 4/8 and 4/4: geometric mean
    # sqrt(0.5) = 0.71, as ratio_ci gives it.
    expected = ratio_ci([4.0, 4.0], [8.0, 4.0])
    assert rows[ROWS[1]][4] == (f"{expected.mean:.2f} [{expected.low:.2f}, "
                                f"{expected.high:.2f}] |")
    assert rows[ROWS[1]][4].startswith("0.71 ")
    # + delta / + horizon: 2/4 and 1/1.
    assert rows[ROWS[3]][4].startswith("0.71 ")


def test_the_section_is_replaced_between_its_markers():
    document = f"intro\n{BEGIN}\nold line\n{END}\noutro\n"
    assert replace_section(document, "| new |\n") == (
        f"intro\n{BEGIN}\n| new |\n{END}\noutro\n")
    with pytest.raises(ValueError, match="markers"):
        replace_section("no markers\n", "| new |\n")
    runs, board = _hand_made()
    with pytest.raises(ValueError, match="not on this bench's board"):
        ablation_table(runs, board, rows=("q_learning", "mine"))
