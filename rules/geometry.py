"""Two-dimensional points and vectors, in metres."""

from __future__ import annotations

import math
from typing import NamedTuple


class Vec(NamedTuple):
    """An immutable 2-D vector or point; supports ``+ - * /`` with vectors and numbers."""

    x: float
    y: float

    def __add__(self, other: object) -> Vec:
        if isinstance(other, Vec):
            return Vec(self.x + other.x, self.y + other.y)
        return NotImplemented

    def __sub__(self, other: object) -> Vec:
        if isinstance(other, Vec):
            return Vec(self.x - other.x, self.y - other.y)
        return NotImplemented

    def __mul__(self, k: object) -> Vec:
        if isinstance(k, int | float) and not isinstance(k, bool):
            return Vec(self.x * k, self.y * k)
        return NotImplemented

    def __rmul__(self, k: object) -> Vec:
        return self.__mul__(k)

    def __truediv__(self, k: object) -> Vec:
        if isinstance(k, int | float) and not isinstance(k, bool):
            return Vec(self.x / k, self.y / k)
        return NotImplemented

    def __neg__(self) -> Vec:
        return Vec(0.0 - self.x, 0.0 - self.y)  # 0.0 - x: no -0.0 for points on an axis

    @property
    def norm(self) -> float:
        """Euclidean length."""
        return math.hypot(self.x, self.y)

    def dist(self, other: Vec) -> float:
        """Euclidean distance to ``other``."""
        return math.hypot(self.x - other.x, self.y - other.y)

    def mirrored(self) -> Vec:
        """The point seen from the other team: rotated half a turn about the centre spot."""
        return Vec(0.0 - self.x, 0.0 - self.y)  # 0.0 - x: no -0.0 for points on an axis


ZERO = Vec(0.0, 0.0)
