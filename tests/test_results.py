import csv
import io
import json
import math

import numpy as np
import pytest

from roledrake.config import load_scenario
from roledrake.output.results import (episodes_csv, learning_summary,
                                      series_csv, write_results)
from roledrake.runner import EpisodeResult


def _result(episode, oes, time=5.0, reached=True, samples=3, dim=3):
    series = {"time": np.arange(samples) * 0.01,
              "alpha": np.full(samples, 0.4),
              **{name: np.ones((samples, dim)) for name in (
                  "f_h", "position", "desired_position", "jerk")}}
    return EpisodeResult(episode=episode, thf=2 * oes, tjerk=3 * oes, oes=oes,
                         completion_time=time if reached else math.nan,
                         reached=reached, violations=episode % 2,
                         mean_alpha=0.4, ticks=5000, max_tracking_error=1e-4,
                         status="reached" if reached else "time limit",
                         thf_integral=0.002 * oes, tjerk_integral=0.003 * oes,
                         overshoot=0.001 * episode, time_outside=0.0,
                         settling_time=0.0 if reached else math.nan,
                         series=series)


def test_summary_compares_first_and_last_five():
    results = [_result(k, oes) for k, oes in enumerate(
        [10, 12, 14, 16, 18] + [15] * 20 + [5, 6, 7, 8, 9])]
    summary = learning_summary(results)
    assert summary["window"] == 5
    assert summary["oes_first_mean"] == pytest.approx(14.0)
    assert summary["oes_last_mean"] == pytest.approx(7.0)
    assert summary["oes_change_percent"] == pytest.approx(-50.0)
    assert summary["oes_fell"] is True
    assert summary["violations_total"] == 15
    # THF and TJerk are the integrals (N s, m/s^2), under unit names.
    assert summary["thf_N_s_first_mean"] == pytest.approx(0.002 * 14.0)
    assert summary["tjerk_m_s2_last_mean"] == pytest.approx(0.003 * 7.0)
    assert not any(key.startswith(("thf_first", "thf_tick"))
                   for key in summary)


def test_summary_window_shrinks_and_skips_unreached_times():
    results = [_result(0, 5.0, time=4.0), _result(1, 6.0, reached=False),
               _result(2, 7.0, time=6.0)]
    summary = learning_summary(results)
    assert summary["window"] == 1
    assert summary["oes_fell"] is False
    assert summary["reached"] == 2
    assert summary["completion_time_s_last_mean"] == pytest.approx(6.0)


def test_tables_have_one_row_per_episode_and_sample():
    results = [_result(0, 1.0), _result(1, 2.0)]
    rows = list(csv.DictReader(io.StringIO(episodes_csv(results))))
    assert [row["episode"] for row in rows] == ["1", "2"]
    assert float(rows[1]["oes"]) == 2.0 and rows[1]["reached"] == "1"
    assert list(rows[0])[:3] == ["episode", "thf_N_s", "tjerk_m_s2"]
    assert float(rows[1]["thf_N_s"]) == results[1].thf_integral
    assert float(rows[1]["thf_tick_sum"]) == results[1].thf
    assert float(rows[1]["tjerk_tick_sum"]) == results[1].tjerk
    assert "completion_time_s" in rows[0] and "thf" not in rows[0]
    table = list(csv.reader(io.StringIO(series_csv(results[0]))))
    assert table[0][:4] == ["time", "alpha", "f_h_x", "f_h_y"]
    assert len(table) == 4 and len(table[0]) == 2 + 4 * 3


def test_write_results_writes_every_file(tmp_path):
    scenario = load_scenario(overrides=["episodes=2"])
    files = write_results(tmp_path, scenario, [_result(0, 3.0),
                                               _result(1, 2.0)],
                          q_table=np.zeros((625, 6)))
    assert sorted(path.name for path in files.values()) == [
        "episodes.csv", "last_episode.csv", "policy.npz", "scenario.yaml",
        "series.csv.gz", "summary.json"]
    assert json.loads((tmp_path / "summary.json").read_text())["oes_fell"]
    assert load_scenario(tmp_path / "scenario.yaml") == scenario
