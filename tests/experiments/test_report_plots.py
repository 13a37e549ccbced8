"""Issue 22: the report's plots were ~400 px, with the legend over the bars, axes without units."""

import matplotlib
import pandas as pd
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from graspsim.experiments import report  # noqa: E402
from graspsim.experiments.report import Rate  # noqa: E402

RATES = {"bh3": {"hook": Rate(8, 10), "power": Rate(10, 10), "chuck": Rate(4, 10)},
         "sah": {"hook": Rate(9, 10), "power": Rate(10, 10), "chuck": Rate(9, 10)},
         "human": {"hook": Rate(10, 10), "power": Rate(10, 10), "chuck": Rate(5, 10)}}
FRAME = pd.DataFrame({
    "hand": ["bh3", "bh3", "sah", "sah"], "status": ["ok"] * 4, "success": [True, False] * 2,
    "force_closure": [True] * 4, "epsilon": [0.05, 0.07, 0.1, 0.02],
    "param_accel": [4.9, 9.81, 4.9, 9.81]})


@pytest.fixture
def figures(monkeypatch):
    """Each figure a plot function closes, kept open for inspection."""
    kept, close = [], plt.close
    monkeypatch.setattr(plt, "close", kept.append)
    yield kept
    for fig in kept:
        close(fig)


PLOTS = {
    "heatmap": lambda p: report.plot_heatmap(RATES, p),
    "bars": lambda p: report.plot_bars(RATES, p),
    "epsilon": lambda p: report.plot_epsilon(FRAME, p),
    "sweep": lambda p: report.plot_sweep(FRAME, "accel", p),
}


@pytest.mark.parametrize("name", sorted(PLOTS))
def test_plots_are_big_with_labelled_axes(name, tmp_path, figures):
    from PIL import Image

    path = PLOTS[name](tmp_path / f"{name}.png")
    width, height = Image.open(path).size
    assert width >= 900 and height >= 550, (width, height)
    ax = figures[-1].axes[0]
    assert ax.get_xlabel() and ax.get_ylabel()
    if name in ("bars", "sweep", "heatmap"):
        label = ax.get_ylabel() if name != "heatmap" else figures[-1].axes[1].get_ylabel()
        assert "(%)" in label, label
    if name == "sweep":
        assert ax.get_xlabel() == "accel (m/s²)"


@pytest.mark.parametrize("name", ["bars", "sweep"])
def test_the_legend_is_outside_the_plotted_area(name, tmp_path, figures):
    PLOTS[name](tmp_path / f"{name}.png")
    fig = figures[-1]
    ax = fig.axes[0]
    fig.canvas.draw()
    legend = ax.get_legend().get_window_extent()
    area = ax.get_window_extent()
    assert legend.x0 >= area.x1, (legend, area)  # to the right of the axes, over no bar
    assert [t.get_text() for t in ax.get_legend().get_texts()] == list(
        RATES if name == "bars" else ["bh3", "sah"])
