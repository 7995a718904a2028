"""Shared test helpers."""

import numpy as np


def crossings(polys, radius):
    """How often a set of closed polygons crosses the circle of ``radius`` (2 per tooth)."""
    n = 0
    for poly in polys:
        r = np.hypot(poly[:, 0], poly[:, 1]) - radius
        n += int(np.count_nonzero(np.sign(r) != np.sign(np.roll(r, 1))))
    return n


def names_key(line: str, key: str) -> bool:
    """``line`` is the command line's refusal naming ``key``: ``hdcad: error: KEY: ...``, or
    ``hdcad: error: KEY = VALUE ...`` where the message starts with the value."""
    return line.startswith((f"hdcad: error: {key}: ", f"hdcad: error: {key} = "))
