"""The grid of a sweep: the outer product of its axes, points numbered in C order.

>>> from tapgrowth.sweep.config import Axis
>>> a = Axis("free_amplitude", "m", (8e-9, 1e-8))
>>> g = Grid((a, Axis("j0_fext", "m", (5e-9, 1.5e-8, 4e-8))))
>>> g.shape, g.size
((2, 3), 6)
>>> g.point(4)
{'free_amplitude': 1e-08, 'j0_fext': 1.5e-08}
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from tapgrowth.sweep.config import Axis

__all__ = ["Grid"]


@dataclass(frozen=True)
class Grid(Sequence[dict[str, float]]):
    """The points of a sweep.  ``grid[i]`` is point ``i``: the fixed values updated with the
    axis values at ``numpy.unravel_index(i, shape)``."""

    axes: tuple[Axis, ...]
    fixed: Mapping[str, float] | None = None

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a) for a in self.axes)

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes)

    def __len__(self) -> int:
        return self.size

    def multi_index(self, flat: int) -> tuple[int, ...]:
        """The multi-index of point ``flat``."""
        if not 0 <= flat < self.size:
            raise IndexError(f"point {flat} is outside a grid of {self.size} points")
        return tuple(int(i) for i in np.unravel_index(flat, self.shape))

    def point(self, flat: int) -> dict[str, float]:
        """Parameters of point ``flat`` (fixed values and axis values, SI)."""
        idx = self.multi_index(flat)
        out = dict(self.fixed or {})
        out.update({a.name: a.values[i] for a, i in zip(self.axes, idx, strict=True)})
        return out

    def __getitem__(self, flat: int) -> dict[str, float]:  # type: ignore[override]
        if isinstance(flat, slice):
            raise TypeError("Grid does not support slicing")
        return self.point(flat)

    def __iter__(self) -> Iterator[dict[str, float]]:
        for i in range(self.size):
            yield self.point(i)
