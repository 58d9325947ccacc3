"""Gymnasium environments of the robot; importing registers them.

``pip install "slit2fnn[gym]"``, then::

    import gymnasium, slit2fnn.envs
    env = gymnasium.make("slit2fnn/DeltaTracking-v0", preset="sim3", residual="pd")

See :class:`DeltaTrackingEnv`; ``slit2fnn/MujocoTracking-v0``
(:class:`MujocoTrackingEnv`, ``model=`` any MuJoCo model) is the same task
on your own robot.
"""

from __future__ import annotations

from .delta_tracking import (
    DEFAULT_ACTION_LIMIT,
    DEFAULT_TORQUE_WEIGHT,
    ENV_ID,
    OBSERVATION_NAMES,
    DeltaTrackingEnv,
)
from .mujoco_tracking import ENV_ID as MUJOCO_ENV_ID
from .mujoco_tracking import MujocoTrackingEnv

__all__ = [
    "DEFAULT_ACTION_LIMIT",
    "DEFAULT_TORQUE_WEIGHT",
    "ENV_ID",
    "MUJOCO_ENV_ID",
    "OBSERVATION_NAMES",
    "DeltaTrackingEnv",
    "MujocoTrackingEnv",
]
