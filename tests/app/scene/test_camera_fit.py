"""The board refits a page's camera when its canvas changes shape, never when only the
viewer's adaptive resolution changes its pixel count (that threw a coach's pan away
mid-drag on a slow machine: CI's headless Chromium lost the pan one run in three)."""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np
import pytest
import viser
from rolecall.app.scene.camera import TopDownCamera
from rolecall.rules import FieldGeometry


class Camera:
    """What the fit reads and writes of a page's camera, and its report callbacks."""

    def __init__(self) -> None:
        self.image_width, self.image_height, self.update_timestamp = 0, 0, 0.0
        self.position = np.zeros(3)
        self.look_at = np.zeros(3)
        self.wxyz = np.array([1.0, 0.0, 0.0, 0.0])  # straight down
        self.fov = self.up_direction = self.max_orbit_distance = self.min_orbit_distance = None
        self.callbacks: list[Callable[[Any], None]] = []

    def on_update(self, fn: Callable[[Any], None]) -> Callable[[Any], None]:
        self.callbacks.append(fn)
        return fn

    def report(self, width: int, height: int) -> None:
        """The page sends its camera (with its canvas size in device pixels)."""
        self.image_width, self.image_height, self.update_timestamp = width, height, 1.0
        for fn in self.callbacks:
            fn(self)


class Client:
    client_id = 7

    def __init__(self) -> None:
        self.camera = Camera()

    @contextlib.contextmanager
    def atomic(self) -> Iterator[None]:
        yield


@pytest.fixture
def camera() -> Iterator[tuple[TopDownCamera, Client]]:
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        top = TopDownCamera(server)
        top.field = FieldGeometry()
        client = Client()
        server.get_clients = lambda: {client.client_id: client}  # type: ignore[method-assign,assignment,return-value]
        top.attach(client)  # type: ignore[arg-type]
        client.camera.report(740, 700)
        yield top, client
    finally:
        server.stop()


def test_a_resolution_change_keeps_the_coachs_pan(camera: tuple[TopDownCamera, Client]) -> None:
    top, client = camera
    panned = np.array(top.fitted[client.client_id][1]) + np.array([1.2, -0.8, 0.0])
    client.camera.look_at = panned.copy()  # the coach panned
    for width, height in [(370, 350), (555, 525), (740, 700), (185, 175)]:  # DPR 0.5 … 1
        client.camera.report(width, height)
        assert np.allclose(client.camera.look_at, panned), (width, height)


def test_a_new_canvas_shape_is_fitted_again(camera: tuple[TopDownCamera, Client]) -> None:
    top, client = camera
    fitted = np.array(top.fitted[client.client_id][1])
    client.camera.look_at = fitted + np.array([1.2, -0.8, 0.0])
    client.camera.report(1040, 700)  # the panel docked away: a wider canvas
    assert np.allclose(client.camera.look_at, top.fitted[client.client_id][1])
    wide = top.fitted[client.client_id][0][2]
    client.camera.report(500, 700)  # narrower than the field: it must stand higher to show it
    assert top.fitted[client.client_id][0][2] > wide
