"""Plane geometry for the warehouse: points, headings, distances.

Headings are in degrees, counter-clockwise from the x axis (east), kept in
``[0, 360)``. Multiples of 90 degrees get exact unit vectors, so axis-aligned
motion is exact and the simulation does not drift by an ulp from one
platform's ``cos`` to another's.
"""

from __future__ import annotations

import math
from typing import NamedTuple

__all__ = ["Point", "distance", "heading_of", "unit", "norm_heading", "heading_delta", "fmt_num"]


class Point(NamedTuple):
    """A point in metres."""

    x: float
    y: float


def distance(a: tuple[float, float], b: tuple[float, float]) -> float:
    """Euclidean distance (``sqrt`` is correctly rounded everywhere, unlike ``hypot`` on old Pythons)."""
    dx = b[0] - a[0]
    dy = b[1] - a[1]
    return math.sqrt(dx * dx + dy * dy)


def norm_heading(deg: float) -> float:
    """``deg`` folded into ``[0, 360)``."""
    deg = deg % 360.0
    return 0.0 if deg >= 360.0 else deg + 0.0


def heading_of(a: tuple[float, float], b: tuple[float, float]) -> float:
    """The heading (degrees) of the direction from ``a`` to ``b``.

    Rounded to a millionth of a degree so that libm differences in
    ``atan2`` never reach the log.
    """
    dx = b[0] - a[0]
    dy = b[1] - a[1]
    if dy == 0.0:
        return 0.0 if dx >= 0.0 else 180.0
    if dx == 0.0:
        return 90.0 if dy > 0.0 else 270.0
    return norm_heading(round(math.degrees(math.atan2(dy, dx)), 6))


_EXACT = {0.0: (1.0, 0.0), 90.0: (0.0, 1.0), 180.0: (-1.0, 0.0), 270.0: (0.0, -1.0)}


def unit(deg: float) -> tuple[float, float]:
    """The unit vector of heading ``deg`` (exact for multiples of 90)."""
    deg = norm_heading(deg)
    exact = _EXACT.get(deg)
    if exact is not None:
        return exact
    rad = math.radians(deg)
    return (math.cos(rad), math.sin(rad))


def heading_delta(src: float, dst: float) -> float:
    """The signed shortest rotation (degrees, in ``(-180, 180]``) from ``src`` to ``dst``."""
    d = (dst - src) % 360.0
    if d > 180.0:
        d -= 360.0
    return d


def fmt_num(value: float, places: int = 2) -> str:
    """A number for the log: fixed decimals, never ``-0.00``."""
    text = f"{value:.{places}f}"
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]
    return text
