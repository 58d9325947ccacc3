"""Gymnasium environments of the robot; importing registers them.

``pip install "slit2fnn[gym]"``, then::

    import gymnasium, slit2fnn.envs
    env = gymnasium.make("slit2fnn/DeltaTracking-v0", preset="sim3", residual="pd")

See :class:`DeltaTrackingEnv`.
"""

from __future__ import annotations

from .delta_tracking import (
    DEFAULT_ACTION_LIMIT,
    DEFAULT_TORQUE_WEIGHT,
    ENV_ID,
    OBSERVATION_NAMES,
    DeltaTrackingEnv,
)

__all__ = ["DEFAULT_ACTION_LIMIT", "DEFAULT_TORQUE_WEIGHT", "ENV_ID", "OBSERVATION_NAMES", "DeltaTrackingEnv"]
