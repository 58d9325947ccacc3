"""The Python half's argument checks: one line naming the argument as given
(the native module checks its own keywords)."""

from __future__ import annotations

import numbers
import os
import sys
from typing import Any

import numpy as np


def shown(value: object) -> str:
    """A value as the user gave it, for a message, cut where it is long."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def number(name: str, value: Any) -> float:
    """A number argument (bool is not one), as a float."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"`{name}` must be a number, got {shown(value)}")
    try:
        return float(value)
    except OverflowError:
        raise ValueError(f"`{name}` is not a number within ±{sys.float_info.max!r}".replace("e+", "e")) from None


def count(name: str, value: Any) -> int:
    """A count argument (threads, runs per batch): an int of at least 1."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"`{name}` must be an int, got {shown(value)}")
    if value < 1:
        raise ValueError(f"invalid parameter: `{name}` = {value} is outside [1, inf)")
    return int(value)


def path(name: str, value: Any) -> str:
    """A path argument: a str or os.PathLike of text."""
    text = os.fspath(value) if isinstance(value, (str, os.PathLike)) else None
    if not isinstance(text, str):
        raise TypeError(f"`{name}` must be a path (str or os.PathLike), got {shown(value)}")
    return text
