"""``slit2fnn/DeltaTracking-v0``: track a run's reference with joint torques.

The same plant, reference, noise and metrics as ``slit2fnn.simulate``, one
control period per step::

    import gymnasium, slit2fnn.envs   # importing registers the environment
    env = gymnasium.make("slit2fnn/DeltaTracking-v0", preset="sim3", residual="pd")
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

- **Observation** (float64, 19): measured joint angles ``q`` (rad) and rates
  ``qd`` (rad/s) -- with the description's sensor noise --, the reference
  ``q_ref``, ``qd_ref``, the errors ``e = q_ref - q``, ``de = qd_ref - qd``,
  and the payload (kg); 18 without the payload (``observe_payload=False``:
  the true payload is privileged information a real controller lacks).
  :data:`OBSERVATION_NAMES` names them.
- **Action** (float64, 3): joint torques in N·m within ``±action_limit``
  (default 20 N·m, about twice the largest holding torque with a 5 kg
  payload), or with ``normalize_action=True`` in ``[-1, 1]``, scaled by
  ``action_limit`` (what ``check_env`` and RL libraries expect). With
  ``residual="pd"`` (or any built-in controller's name) the action is added
  to that controller's torque, the usual residual-RL set-up.
- **Reward**: ``-|e|² - torque_weight |u|²`` after the step, ``e`` in rad
  (measured, or the true error with ``reward_error="true"``) and ``u`` the
  applied torque in N·m (``penalize="torque"``, the default) or the action
  alone (``penalize="action"``: a residual controller's own torque, gravity
  holding included, is then free, and the return shows the tracking). The
  default weight 1e-4 makes 1 N·m cost as much as 10 mrad of error. Scale:
  sim 3 with the PD residual and a zero action returns about -105 with
  ``penalize="torque"``, -41 of it the torque (mostly the holding torque,
  which no policy can avoid), and about -64 with ``penalize="action"``, its
  tracking error alone.
- **terminated** when the robot leaves its workspace (joint limits,
  reachable positions) or its state stops being finite, with
  ``-termination_penalty`` added to that step's reward (default 0; with every
  reward negative, ending early could otherwise pay); **truncated** at the
  end of the run's duration. A step after either raises ``RuntimeError``:
  call ``reset()``.
- ``reset(seed=..., options={"spec": ..., **keywords})``: a run description
  (``slit2fnn.run_spec``), or the environment's with ``simulate``'s keywords
  on top (``{"preset": "sim3"}`` starts from that preset instead); ``seed``
  seeds the sensor noise, and a reset without one draws the noise's seed from
  ``self.np_random``. ``info["report"]`` at the end holds the run's metrics.
- Pickling and ``copy.deepcopy`` keep an episode in progress (its actions are
  replayed, bit for bit); an environment steps on the thread that reset it.

No rendering (``render_mode`` must be None, ``render()`` returns None); log a
run with ``slit2fnn.simulate(..., mcap=...)`` to see it in Foxglove.
"""

from __future__ import annotations

import threading
from typing import TYPE_CHECKING, Any, Dict, List, Literal, Optional, Tuple, Union

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as _missing:  # pragma: no cover - the extra is not installed
    raise ImportError('slit2fnn.envs needs gymnasium: pip install "slit2fnn[gym]"') from _missing

from .. import _check, _native, run_spec

if TYPE_CHECKING:
    from typing_extensions import Unpack

    from ..options import FloatArray, Path, RunOptions

#: The observation's entries, in order.
OBSERVATION_NAMES = tuple(
    [f"{n}{j}" for n in ("q", "qd", "q_ref", "qd_ref", "e", "de") for j in (1, 2, 3)] + ["payload_kg"]
)

#: The action's bound, N·m.
DEFAULT_ACTION_LIMIT = 20.0

#: Weight of the torque (or action) in the reward, 1/(N·m)² in units of rad².
DEFAULT_TORQUE_WEIGHT = 1e-4

ENV_ID = "slit2fnn/DeltaTracking-v0"

#: What an observation, reward, termination, truncation and info are.
StepReturn = Tuple["FloatArray", float, bool, bool, Dict[str, Any]]


def _positive(name: str, value: Any, unit: str) -> float:
    v = _check.number(name, value)
    if not (np.isfinite(v) and v > 0):
        raise ValueError(f"invalid parameter: `{name}` = {v} is outside (0, inf){unit}")
    return v


def _choice(name: str, value: Any, allowed: Tuple[str, ...]) -> str:
    if value not in allowed:
        raise ValueError(f"invalid parameter: `{name}` = {_check.shown(value)} is not one of {', '.join(allowed)}")
    return str(value)


class DeltaTrackingEnv(gymnasium.Env["FloatArray", "FloatArray"]):
    """Track the reference of a run description with joint torques (see the
    module's documentation for the spaces, the reward and the options).

    ``spec`` and ``**keywords`` describe the run as for ``simulate``
    (default: the helix without payload, 8 s at 1 kHz); ``residual`` names a
    built-in controller the action is added to; ``action_limit`` (N·m)
    bounds the action; ``torque_weight`` weighs the torque in the reward.
    """

    metadata: Dict[str, Any] = {"render_modes": [], "render_fps": 1000}

    def __init__(
        self,
        spec: Optional[Union[Dict[str, Any], Path]] = None,
        *,
        residual: Optional[str] = None,
        action_limit: float = DEFAULT_ACTION_LIMIT,
        normalize_action: bool = False,
        torque_weight: float = DEFAULT_TORQUE_WEIGHT,
        penalize: Literal["torque", "action"] = "torque",
        reward_error: Literal["measured", "true"] = "measured",
        termination_penalty: float = 0.0,
        observe_payload: bool = True,
        render_mode: Optional[str] = None,
        **keywords: Unpack[RunOptions],
    ) -> None:
        if render_mode is not None:
            raise ValueError(f"invalid parameter: `render_mode` = {render_mode!r}: this environment does not render")
        if "torque_limit" in keywords:
            raise TypeError(
                "`torque_limit` is the actuator's saturation in a run (simulate's keyword); "
                "the bound of the environment's action is `action_limit` (N·m)"
            )
        self.action_limit = _positive("action_limit", action_limit, " N·m")
        weight = _check.number("torque_weight", torque_weight)
        if not (np.isfinite(weight) and weight >= 0):
            raise ValueError(f"invalid parameter: `torque_weight` = {weight} is outside [0, inf)")
        penalty = _check.number("termination_penalty", termination_penalty)
        if not (np.isfinite(penalty) and penalty >= 0):
            raise ValueError(f"invalid parameter: `termination_penalty` = {penalty} is outside [0, inf)")
        if residual is not None and not isinstance(residual, str):
            raise TypeError(
                f"`residual` must be a built-in controller's name (str) or None, got {_check.shown(residual)}"
            )
        for name, flag in [("normalize_action", normalize_action), ("observe_payload", observe_payload)]:
            if not isinstance(flag, bool):
                raise TypeError(f"`{name}` must be True or False, got {_check.shown(flag)}")
        self.penalize = _choice("penalize", penalize, ("torque", "action"))
        self.reward_error = _choice("reward_error", reward_error, ("measured", "true"))
        self.spec_dict = run_spec(spec, **keywords)
        self.residual = residual
        self.normalize_action = normalize_action
        self.torque_weight = weight
        self.termination_penalty = penalty
        self.observe_payload = observe_payload
        self.render_mode = None
        # A step a control period: the rate a recording of the run would play at.
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self.spec_dict["dt_s"]))
        size = len(OBSERVATION_NAMES) - (0 if observe_payload else 1)
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float64)
        bound = 1.0 if normalize_action else self.action_limit
        self.action_space = spaces.Box(-bound, bound, shape=(3,), dtype=np.float64)
        self._episode: Optional[_native.Episode] = None
        self._spec: Optional[Dict[str, Any]] = None
        self._torques: List[List[float]] = []
        self._ended: Optional[str] = None
        self._thread = threading.get_ident()

    def _observe(self, obs: FloatArray) -> FloatArray:
        return obs if self.observe_payload else obs[:-1]

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[FloatArray, Dict[str, Any]]:
        super().reset(seed=seed)
        spec = self.spec_dict
        if options is not None and not isinstance(options, dict):
            raise TypeError(f"`options` must be a dict of `spec` and run_spec's keywords, got {_check.shown(options)}")
        if options:
            given = dict(options)
            base = given.pop("spec", None)
            # A preset is where a description starts: it replaces the
            # environment's, which the other keywords change.
            if base is None and "preset" not in given:
                base = spec
            spec = run_spec(base, **given)
        # The sensor noise: the seed given, or one drawn from the
        # environment's generator (seeded by the first reset's seed).
        noise_seed = int(seed) if seed is not None else int(self.np_random.integers(0, 2**63))
        self._start(dict(spec, seed=noise_seed))
        assert self._episode is not None
        return self._observe(self._episode.observation()), {"t": self._episode.t}

    def _start(self, spec: Dict[str, Any]) -> None:
        self._episode = _native.Episode(spec, residual=self.residual)
        self._spec = spec
        self._torques = []
        self._ended = None
        self._thread = threading.get_ident()

    def _torque(self, action: Any) -> List[float]:
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise TypeError(f"`action` must be 3 joint torques in N·m, got {_check.shown(action)}") from None
        if a.size != 3:
            raise ValueError(f"`action` must be 3 joint torques in N·m, got an array of shape {a.shape}")
        # Clipped on Python floats by comparisons: numpy's per-element calls
        # and even `min`/`max` cost more than the simulation step. A NaN
        # fails both comparisons and goes through, for the native step to
        # refuse.
        values: List[float] = a.ravel().tolist()
        lim = self.action_limit
        if self.normalize_action:
            values = [(-1.0 if x < -1.0 else 1.0 if x > 1.0 else x) * lim for x in values]
        # As the native step clips them (the torques kept for a replay are
        # the ones applied).
        return [-lim if x < -lim else lim if x > lim else x for x in values]

    def step(self, action: Any) -> StepReturn:
        if self._episode is None:
            raise RuntimeError("call reset() before step()")
        if threading.get_ident() != self._thread:
            raise RuntimeError(
                "this environment was reset on another thread: step it on that thread "
                "(or pickle it and step the copy here)"
            )
        if self._ended is not None:
            raise RuntimeError(f"the episode has ended ({self._ended}): call reset() before step()")
        # Clipping, the step, the observation and the reward in one native
        # call (a few numpy operations on 3 numbers would cost as much as
        # the simulation step).
        torques = self._torque(action)
        obs, reward, terminated, reason = self._episode.step(
            torques,
            self.action_limit,
            self.torque_weight,
            penalize_action=self.penalize == "action",
            true_error=self.reward_error == "true",
        )
        self._torques.append(torques)
        truncated = bool(self._episode.done and not terminated)
        info: Dict[str, Any] = {"t": self._episode.t}
        if reason:
            info["reason"] = reason
        if terminated:
            reward -= self.termination_penalty
            self._ended = f"terminated at t = {self._episode.t:.3f} s: {reason}"
        elif truncated:
            self._ended = f"truncated at the run's end, t = {self._episode.t:.3f} s"
        if terminated or truncated:
            info["report"] = self._episode.report()
        return self._observe(obs), float(reward), bool(terminated), truncated, info

    def render(self) -> None:
        """Nothing: the environment does not render (``render_mode`` None)."""
        return None

    def __getstate__(self) -> Dict[str, Any]:
        state = dict(self.__dict__)
        # The native episode is not picklable: it is rebuilt from its
        # description and the torques applied so far.
        state["_episode"] = None
        state["_in_progress"] = self._episode is not None
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        in_progress = state.pop("_in_progress", False)
        self.__dict__.update(state)
        if in_progress and self._spec is not None:
            torques, ended = self._torques, self._ended
            self._start(self._spec)
            assert self._episode is not None
            for t in torques:
                self._episode.apply(t)
            self._torques, self._ended = torques, ended


gymnasium.register(id=ENV_ID, entry_point="slit2fnn.envs.delta_tracking:DeltaTrackingEnv")
