"""Three-valued verdicts (holds / refuted / inconclusive), the rule texts
built from the claims' windows, and the "Why" measures on synthetic
input."""

import importlib.util
from pathlib import Path

import numpy as np

from roledrake.experiments import claims, verdict_rules
from roledrake.experiments.mechanism import Replay, after_switch, change_rate
from roledrake.experiments.stats import Estimate

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "reproduce.py"


def _ci(low, high):
    return Estimate((low + high) / 2, low, high, 5)


def test_sign_test_is_three_valued():
    assert claims.sign_test(_ci(1, 2)) == "holds"
    assert claims.sign_test(_ci(-2, -1)) == "refuted"
    assert claims.sign_test(_ci(-1, 1)) == "inconclusive"
    assert claims.sign_test(_ci(-2, -1), above=False) == "holds"
    # No interval (one run) decides nothing.
    assert claims.sign_test(Estimate(3.0, np.nan, np.nan, 1)) == (
        "inconclusive")


def test_equivalence_test_refutes_only_outside_the_band():
    assert claims.equivalence_test(_ci(-0.01, 0.01), 0.02) == "holds"
    assert claims.equivalence_test(_ci(0.03, 0.05), 0.02) == "refuted"
    assert claims.equivalence_test(_ci(-0.05, -0.03), 0.02) == "refuted"
    assert claims.equivalence_test(_ci(0.01, 0.03), 0.02) == "inconclusive"


def test_a_refuted_part_refutes_the_claim():
    assert claims.combined({"a": "holds", "b": "holds"}).startswith(
        "holds (")
    assert claims.combined({"a": "holds", "b": "inconclusive"}) == (
        "inconclusive (a: holds; b: inconclusive)")
    assert claims.combined({"a": "inconclusive", "b": "refuted"}
                           ).startswith("refuted")
    assert claims.combined({"a": "refuted"}) == "refuted"


def test_rule_texts_follow_the_windows():
    rules = verdict_rules(30, 0.4, 5)
    assert "OES(installations 1-5) - OES(26-30)" in rules[1]
    assert "installations 25-30" in rules[1]
    assert "+-2%" in rules[1]
    short = verdict_rules(10, 0.6, 5)
    assert "OES(installations 1-5) - OES(6-10)" in short[1]
    assert "installations 5-10" in short[1]
    assert "alpha(start) - 0.6" in short[3]
    assert "installations 6-10 of each w1" in short[6]


def _replay(roles, increments):
    roles = np.asarray(roles, float)
    return Replay(roles, np.zeros(roles.size, int), np.asarray(increments,
                                                               float),
                  float(np.sum(increments)), 0.0, 0.0)


def test_after_switch_counts_the_window_after_each_switch():
    # One switch at step 3; a 2-step window covers steps 3 and 4.
    replayed = _replay([0.4, 0.4, 0.4, 1.0, 1.0, 1.0, 1.0, 1.0],
                       [1, 1, 1, 10, 4, 1, 1, 1])
    window = after_switch(replayed, window=2)
    assert window["tjerk_share"] == 14 / 20
    assert window["time_share"] == 2 / 8
    assert after_switch(_replay([0.4] * 4, [1] * 4))["tjerk_share"] == 0


def test_change_rate():
    assert change_rate(np.array([1, 1, 2, 2, 3])) == 0.5
    assert np.isnan(change_rate(np.array([1])))


def test_update_writes_the_marked_block(tmp_path):
    spec = importlib.util.spec_from_file_location("reproduce", SCRIPT)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    page = tmp_path / "page.md"
    page.write_text(f"intro\n{script.BEGIN}\nold table\n{script.END}\nend\n")
    script.update(page, "| new | table |\n", 61.0, "2")
    text = page.read_text()
    assert "old table" not in text and "| new | table |" in text
    assert text.startswith("intro\n") and text.endswith(f"{script.END}\nend\n")
    assert "61 s (1.0 min) wall with 2 workers" in text
