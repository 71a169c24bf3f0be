"""Pixel helpers shared by the render tests: read the colour of a cell out of a frame."""

from __future__ import annotations

import numpy as np


def cell(frame: np.ndarray, cs: int, row: int, col: int) -> np.ndarray:
    """(cs, cs, 3) int pixels of one cell."""
    return frame[row * cs:(row + 1) * cs, col * cs:(col + 1) * cs].astype(int)


def centre(frame: np.ndarray, cs: int, row: int, col: int) -> np.ndarray:
    """The pixel at the middle of a cell, as ints."""
    return frame[row * cs + cs // 2, col * cs + cs // 2].astype(int)


def corner(frame: np.ndarray, cs: int, row: int, col: int) -> np.ndarray:
    """A pixel near the top-left corner of a cell, inside any grid line and away from a robot disc."""
    off = 1 if cs >= 8 else 0
    return frame[row * cs + off + (1 if cs >= 16 else 0), col * cs + off + (1 if cs >= 16 else 0)].astype(int)


def is_green(rgb: np.ndarray) -> bool:
    r, g, b = (int(v) for v in rgb)
    return g > r + 40 and g > b + 40


def is_blue(rgb: np.ndarray) -> bool:
    r, g, b = (int(v) for v in rgb)
    return b > r + 40 and b > g + 30


def is_dark(rgb: np.ndarray) -> bool:
    return int(np.max(rgb)) < 80
