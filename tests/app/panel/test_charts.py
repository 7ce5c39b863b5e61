"""SwapPlot: a chart's shape changes without touching the options of the chart shown."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import numpy as np
import pytest
import viser
import viser.uplot
from rolecall.app.panel.charts import SwapPlot


@pytest.fixture()
def server() -> Iterator[viser.ViserServer]:
    s = viser.ViserServer(port=0, verbose=False)
    try:
        yield s
    finally:
        s.stop()


def shape(label: str) -> dict[str, Any]:
    return {
        "series": (viser.uplot.Series(label=label), viser.uplot.Series(label="y")),
        "axes": (viser.uplot.Axis(label=label), viser.uplot.Axis()),
        "title": "t",
    }


def test_a_new_shape_goes_to_the_hidden_chart_and_the_shown_one_keeps_its_options(
    server: viser.ViserServer,
) -> None:
    plot = SwapPlot(server.gui, (np.arange(3.0), np.zeros(3)), shape("frame"))
    sent: list[tuple[int, str, bool]] = []  # (chart, option, shown when sent)
    for i, h in enumerate(plot._plots):
        original = h._queue_update

        def record(name: str, value: Any, i: int = i, h: Any = h, original: Any = original) -> None:
            sent.append((i, name, bool(h.visible) and name != "visible"))
            original(name, value)

        h._queue_update = record  # type: ignore[method-assign]
    first = plot.handle
    plot.show((np.arange(4.0), np.ones(4)))  # same shape: data only
    assert plot.handle is first and len(first.data[0]) == 4
    plot.show((np.linspace(0, 1, 5), np.ones(5)), shape("time (s)"))
    assert plot.handle is not first and not first.visible and plot.handle.visible
    assert plot.handle.axes[0]["label"] == "time (s)" and len(plot.handle.data[0]) == 5
    assert first.axes[0]["label"] == "frame"  # the old chart was not changed
    plot.show((np.arange(6.0), np.ones(6)), shape("frame"))
    assert plot.handle is first and first.visible and len(first.data[0]) == 6
    changed_while_shown = [(i, n) for i, n, shown in sent if shown and n != "data"]
    assert not changed_while_shown, changed_while_shown
    assert plot.swaps == 2


def test_a_chart_made_hidden_shows_on_the_first_show(server: viser.ViserServer) -> None:
    plot = SwapPlot(server.gui, (np.arange(2.0), np.zeros(2)), shape("frame"), shown=False)
    assert not plot._plots[0].visible and not plot._plots[1].visible
    plot.show((np.arange(3.0), np.zeros(3)))
    assert plot.handle.visible and plot.shown
