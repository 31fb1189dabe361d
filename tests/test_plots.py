"""The run's figures read as a paper's: lower is better and the compared
windows are marked on the learning curve, episodes tick in whole numbers,
no axis carries an offset label, and alpha_1 is drawn as a 1 s running
mean over a light trace."""

import numpy as np
import pytest

from roledrake.output import plots
from roledrake.output.results import EpisodeResult


def _result(episode, oes, series=None):
    return EpisodeResult(
        episode=episode, thf=1e6 + oes, tjerk=3e6 + oes, oes=oes,
        completion_time=5.0, reached=True, violations=0, mean_alpha=0.5,
        ticks=5000, max_tracking_error=1e-4, status="reached",
        # Values near 1e6 with small differences: what made matplotlib
        # put a "+1e6" offset label on the axis.
        thf_integral=1e6 + oes, tjerk_integral=2e6 + oes, overshoot=0.0,
        time_outside=0.0, settling_time=0.0, series=series or {})


@pytest.fixture
def figures(monkeypatch, tmp_path):
    """The figures the plots would save, drawn, instead of PNG files."""
    drawn = []

    def keep(figure, path):
        figure.canvas.draw()
        drawn.append(figure)
        return path
    monkeypatch.setattr(plots, "_save", keep)
    return drawn


def test_the_learning_curve_says_lower_is_better_and_marks_the_windows(
        figures, tmp_path):
    results = [_result(k, 20.0 - 0.5 * k) for k in range(12)]
    plots.plot_learning_curve(results, tmp_path / "curve.png")
    figure, = figures
    assert "lower is better" in figure._suptitle.get_text()
    for ax in figure.axes:
        # The first and last 5 episodes the summary compares, shaded.
        spans = sorted((round(patch.get_x(), 6),
                        round(patch.get_x() + patch.get_width(), 6))
                       for patch in ax.patches)
        assert spans == [(0.5, 5.5), (7.5, 12.5)]
        low, high = ax.get_xlim()
        ticks = [t for t in ax.get_xticks() if low <= t <= high]
        assert ticks and all(float(t).is_integer() for t in ticks)
        assert ax.yaxis.get_major_formatter().get_offset() == ""
    labels = [text.get_text() for text in figure.axes[0].get_legend()
              .get_texts()]
    assert "compared: first and last 5" in labels
    assert [ax.get_ylabel() for ax in figure.axes][1:3] == [
        "THF (N s)", "TJerk (m/s$^2$)"]


def test_alpha_is_a_running_mean_over_a_light_trace(figures, tmp_path):
    time = np.arange(0, 4, 0.01)
    alpha = np.where(np.arange(time.size) % 2, 1.0, 0.1)   # 100 Hz switching
    series = {"time": time, "alpha": alpha,
              "f_h": np.ones((time.size, 1)), "position": np.zeros(
                  (time.size, 1)), "desired_position": np.zeros(
                  (time.size, 1)), "jerk": np.zeros((time.size, 1))}
    plots.plot_episode(_result(0, 1.0, series), tmp_path / "episode.png")
    top = figures[0].axes[0]
    trace, mean = top.lines[:2]
    assert trace.get_alpha() < 0.5 and mean.get_linewidth() > 1
    middle = mean.get_ydata()[50:-50]
    assert np.allclose(middle, 0.55, atol=0.01)
    assert "1 s running mean" in [t.get_text() for t in
                                  top.get_legend().get_texts()]


def test_the_running_mean_cuts_its_window_at_the_ends():
    values = np.array([0.0, 0.0, 3.0, 3.0])
    assert plots.running_mean(values, 3) == pytest.approx(
        [0.0, 1.0, 2.0, 3.0])
    assert plots.running_mean(values, 1) == pytest.approx(values)
    assert plots.running_mean(np.full(5, 0.4), 100) == pytest.approx(
        np.full(5, 0.4))
