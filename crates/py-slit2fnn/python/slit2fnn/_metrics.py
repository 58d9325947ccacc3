"""Tracking figures shared by ``slit2fnn.mujoco``, ``slit2fnn.tune`` and
the docs' tables: one definition of "after the takeover"."""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np


def after_takeover(t: Any, e: Any, takeover: Optional[float]) -> Tuple[Any, float]:
    """Each joint's RMSE of the errors ``e`` ((N, n), rad) at times ``t``
    ((N,), s) from the ``takeover`` (s) on, or over the run's second half
    where there is none (a baseline, or a network that never took over);
    and the time it starts."""
    t, e = np.asarray(t), np.asarray(e)
    start = takeover if takeover is not None and takeover < t[-1] else t[-1] / 2
    after = t >= start
    return np.sqrt((e[after] ** 2).mean(axis=0)), float(start)
