"""The Gymnasium environment under its earlier name: :mod:`slit2fnn.envs`
holds it (importing either registers ``slit2fnn/DeltaTracking-v0``)."""

from __future__ import annotations

from .envs import DEFAULT_ACTION_LIMIT, DEFAULT_TORQUE_WEIGHT, ENV_ID, OBSERVATION_NAMES, DeltaTrackingEnv

__all__ = ["DEFAULT_ACTION_LIMIT", "DEFAULT_TORQUE_WEIGHT", "ENV_ID", "OBSERVATION_NAMES", "DeltaTrackingEnv"]
