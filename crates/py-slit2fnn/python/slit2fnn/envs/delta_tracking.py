"""A Gymnasium environment of the Delta robot: the same plant, reference,
noise and metrics as ``slit2fnn.simulate``, one control period per step.

``pip install "slit2fnn[gym]"``, then::

    import gymnasium, slit2fnn.gym   # importing registers the environment
    env = gymnasium.make("slit2fnn/DeltaTracking-v0")
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

- **Observation** (float64, 19): measured joint angles ``q`` (rad) and rates
  ``qd`` (rad/s) -- with the description's sensor noise --, the reference
  ``q_ref``, ``qd_ref``, the errors ``e = q_ref - q``, ``de = qd_ref - qd``,
  and the payload (kg). :data:`OBSERVATION_NAMES` names them.
- **Action** (float64, 3): joint torques in N·m, within ``±torque_limit``
  (default 20 N·m, about twice the largest holding torque with a 5 kg
  payload); with ``residual="pd"`` (or any built-in controller's name) the
  action is added to that controller's torque, the usual residual-RL set-up.
- **Reward**: ``-|e|² - torque_weight |τ|²`` after the step, ``e`` in rad
  and ``τ`` the applied torque in N·m (default weight 1e-4: 1 N·m costs as
  much as 10 mrad of error).
- **terminated** when the robot leaves its workspace (joint limits,
  reachable positions) or its state stops being finite; **truncated** at
  the end of the run's duration.
- ``reset(seed=..., options={"spec": ..., **keywords})``: any run
  description (``slit2fnn.run_spec``: presets, payload events, noise, a
  sweep's drawn run), keywords as ``simulate``'s; ``seed`` seeds the sensor
  noise. ``info["report"]`` at the end holds the run's metrics.

No rendering (``render_mode`` must be None); log a run with
``slit2fnn.simulate(..., mcap=...)`` to see it in Foxglove.
"""

from __future__ import annotations

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as e:  # pragma: no cover - the extra is not installed
    raise ImportError('slit2fnn.gym needs gymnasium: pip install "slit2fnn[gym]"') from e

from . import _check, _native, run_spec

#: The observation's entries, in order.
OBSERVATION_NAMES = tuple(
    [f"{n}{j}" for n in ("q", "qd", "q_ref", "qd_ref", "e", "de") for j in (1, 2, 3)] + ["payload_kg"])

#: Torque bound of the action space, N·m.
DEFAULT_TORQUE_LIMIT = 20.0

#: Weight of the torque in the reward, 1/(N·m)² in units of rad².
DEFAULT_TORQUE_WEIGHT = 1e-4

ENV_ID = "slit2fnn/DeltaTracking-v0"


class DeltaTrackingEnv(gymnasium.Env):
    """Track the reference of a run description with joint torques.

    ``spec`` and ``**keywords`` describe the run as for ``simulate``
    (default: the helix without payload, 8 s at 1 kHz); ``residual`` names
    a built-in controller the action is added to; ``torque_limit`` (N·m)
    bounds the action; ``torque_weight`` weighs the torque in the reward.
    """

    metadata = {"render_modes": []}

    def __init__(self, spec=None, *, residual=None, torque_limit=DEFAULT_TORQUE_LIMIT,
                 torque_weight=DEFAULT_TORQUE_WEIGHT, render_mode=None, **keywords):
        if render_mode is not None:
            raise ValueError(f"invalid parameter: `render_mode` = {render_mode!r}: this environment does not render")
        torque_limit = _check.number("torque_limit", torque_limit)
        torque_weight = _check.number("torque_weight", torque_weight)
        if not (np.isfinite(torque_limit) and torque_limit > 0):
            raise ValueError(f"invalid parameter: `torque_limit` = {torque_limit} is outside (0, inf) N·m")
        if not (np.isfinite(torque_weight) and torque_weight >= 0):
            raise ValueError(f"invalid parameter: `torque_weight` = {torque_weight} is outside [0, inf)")
        if residual is not None and not isinstance(residual, str):
            raise TypeError(f"`residual` must be a built-in controller's name (str) or None, got {_check.shown(residual)}")
        self.spec_dict = run_spec(spec, **keywords)
        self.residual = residual
        self.torque_limit = float(torque_limit)
        self.torque_weight = float(torque_weight)
        self.render_mode = None
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(len(OBSERVATION_NAMES),), dtype=np.float64)
        self.action_space = spaces.Box(-self.torque_limit, self.torque_limit, shape=(3,), dtype=np.float64)
        self._episode = None

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        spec = self.spec_dict
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"`options` must be a dict of `spec` and run_spec's keywords, got {_check.shown(options)}")
        if options:
            options = dict(options)
            spec = run_spec(options.pop("spec", spec), **options)
        if seed is not None:
            spec = dict(spec, seed=int(seed))
        self._episode = _native.Episode(spec, residual=self.residual)
        return self._episode.observation(), {"t": self._episode.t}

    def step(self, action):
        if self._episode is None:
            raise RuntimeError("call reset() before step()")
        # Clipping, the step, the observation and the reward in one native
        # call (a few numpy operations on 3 numbers would cost as much as
        # the simulation step).
        try:
            torques = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"`action` must be 3 joint torques in N·m, got {_check.shown(action)}") from None
        if torques.size != 3:
            raise ValueError(f"`action` must be 3 joint torques in N·m, got an array of shape {torques.shape}")
        obs, reward, terminated, reason = self._episode.step(
            torques.reshape(3).tolist(), self.torque_limit, self.torque_weight)
        truncated = bool(self._episode.done and not terminated)
        info = {"t": self._episode.t}
        if reason:
            info["reason"] = reason
        if terminated or truncated:
            info["report"] = self._episode.report()
        return obs, reward, bool(terminated), truncated, info


gymnasium.register(id=ENV_ID, entry_point="slit2fnn.gym:DeltaTrackingEnv")
