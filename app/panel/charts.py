"""A uPlot chart in the panel whose shape can change while the page shows it.

viser's page keeps a chart's x window *relative* to its data across data updates. When a
shown chart's options change (its series, axes, scales or title), uplot-react rebuilds the
chart, and if the data changes in the same update the kept window lands far off the new data:
the timeline read in frame numbers 1,032-1,097 while its data had moved to seconds 0-3 and
drew nothing, for good. Removing the chart and adding a new one instead makes the page log
"Tried to update non-existent component" whenever a data update for the old one is still
queued in the same batch (the page applies GUI updates after removals).

:class:`SwapPlot` therefore keeps two charts in one place and never changes the options of the
one shown: a new shape goes to the hidden chart (hidden charts are not mounted), with its data,
and the two swap visibility in the same update, so the page mounts it fresh.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import viser

Shape = dict[str, Any]
"""``add_uplot`` options other than data, order and visibility (series, axes, scales, ...)."""


class SwapPlot:
    """Two uPlot charts taking turns in one slot of the panel (see the module's docstring).

    Create it inside the container's ``with`` block; call :meth:`show` inside ``atomic()``.

    Args:
        gui: The server's GUI.
        data: The first data (x and one array per series).
        shape: The first shape.
        order: Place in the panel (both charts share it).
        shown: Whether the first chart shows from the start (False: nothing until :meth:`show`).
    """

    def __init__(
        self,
        gui: viser.GuiApi,
        data: tuple[np.ndarray, ...],
        shape: Shape,
        *,
        order: float | None = None,
        shown: bool = True,
    ) -> None:
        self._plots = [
            gui.add_uplot(data, **shape, order=order, visible=shown),
            gui.add_uplot(data, **shape, order=order, visible=False),
        ]
        self._shapes: list[Shape] = [dict(shape), dict(shape)]
        self._front = 0
        self.shown = shown
        self.swaps = 0

    @property
    def handle(self) -> viser.GuiUplotHandle:
        """The chart the page shows (or would show: the first, before anything is shown)."""
        return self._plots[self._front]

    @property
    def shape(self) -> Shape:
        """The shown chart's shape."""
        return dict(self._shapes[self._front])

    def show(self, data: tuple[np.ndarray, ...], shape: Shape | None = None) -> None:
        """Shows ``data`` with ``shape`` (None: the shape shown now).

        Same shape: the shown chart's data alone is updated. Another shape: the hidden chart
        takes the shape and the data, then the two swap.
        """
        front = self._plots[self._front]
        if shape is None or shape == self._shapes[self._front]:
            front.data = data
            if not self.shown:
                front.visible = True
                self.shown = True
            return
        back_index = 1 - self._front
        back = self._plots[back_index]
        for name, value in shape.items():
            if self._shapes[back_index].get(name) != value:
                setattr(back, name, value)
        back.data = data
        self._shapes[back_index] = dict(shape)
        back.visible = True
        front.visible = False
        self._front = back_index
        self.shown = True
        self.swaps += 1

    def reshape(self, **changes: Any) -> None:
        """Shows the current data with some options changed (``title=...``)."""
        self.show(self.handle.data, {**self._shapes[self._front], **changes})


__all__ = ["Shape", "SwapPlot"]
