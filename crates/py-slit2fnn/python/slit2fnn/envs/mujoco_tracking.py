"""``slit2fnn/MujocoTracking-v0``: track a reference on any MuJoCo model with
joint torques, one control period per step::

    import gymnasium, slit2fnn.envs   # importing registers the environment
    env = gymnasium.make("slit2fnn/MujocoTracking-v0", model="pusher.xml", residual="slit2fnn")
    obs, info = env.reset(seed=1)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

The robot, reference and controllers are ``slit2fnn.mujoco.track``'s:

- ``model``: a path, an MJCF string or a ``mujoco.MjModel``; ``actuators``
  which motor actuators the action drives (default all); ``reference`` a
  function ``t -> (q, qd, qdd)`` or an array, as for ``track`` (default
  ``Sines(model)``); ``duration`` (s, default 6); ``control_dt`` (s,
  default the model's timestep).
- **Observation** (float64, 6 n): measured angles ``q``, rates ``qd``, the
  reference's ``q_ref``, ``qd_ref``, and the errors ``e``, ``de``.
- **Action** (float64, n): joint torques in N·m within each actuator's
  torque limit (``ctrlrange × gear``; ``action_limit`` N·m where the
  actuator has none, default 10), or with ``normalize_action=True`` in
  ``[-1, 1]``, scaled by those limits. With ``residual`` ("pd",
  "slit2fnn", "t1fnn") the action is added to that controller's torque,
  the controller's settings ``track``'s defaults (``settings`` overrides
  them).
- **Reward**: ``-|e|² - torque_weight |u|²`` after the step, ``u`` the
  action (default weight 1e-4: 1 N·m costs as much as 10 mrad).
- **terminated** when MuJoCo finds the state non-finite (it resets it);
  **truncated** at the reference's end. A step after either raises
  ``RuntimeError``: call ``reset()``.
- ``reset(seed=...)``: the controlled joints on the reference's start, each
  angle moved by a uniform draw of ``±init_noise`` rad (default 0) from
  ``self.np_random``.
"""

from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

try:
    import gymnasium
    from gymnasium import spaces
except ImportError as _missing:  # pragma: no cover - the extra is not installed
    raise ImportError('slit2fnn.envs needs gymnasium: pip install "slit2fnn[gym]"') from _missing

ENV_ID = "slit2fnn/MujocoTracking-v0"

#: The action's bound where an actuator has no ``ctrlrange``, N·m.
DEFAULT_UNLIMITED_ACTION = 10.0

StepReturn = Tuple[Any, float, bool, bool, Dict[str, Any]]


class MujocoTrackingEnv(gymnasium.Env[Any, Any]):
    """Track a reference on a MuJoCo model with joint torques (see the
    module's documentation for the spaces, the reward and the options)."""

    metadata: Dict[str, Any] = {"render_modes": [], "render_fps": 100}

    def __init__(
        self,
        model: Any,
        reference: Any = None,
        *,
        duration: float = 6.0,
        actuators: Optional[Sequence[Union[int, str]]] = None,
        control_dt: Optional[float] = None,
        residual: Optional[str] = None,
        settings: Optional[Dict[str, Any]] = None,
        normalize_action: bool = False,
        action_limit: float = DEFAULT_UNLIMITED_ACTION,
        torque_weight: float = 1e-4,
        init_noise: float = 0.0,
        render_mode: Optional[str] = None,
    ) -> None:
        import mujoco

        from .. import mujoco as smj
        from .._native import Joints

        if render_mode is not None:
            raise ValueError(f"invalid parameter: `render_mode` = {render_mode!r}: this environment does not render")
        for name, v, strict, unit in (
            ("action_limit", action_limit, True, " N·m"),
            ("torque_weight", torque_weight, False, ""),
            ("init_noise", init_noise, False, " rad"),
        ):
            ok = isinstance(v, (int, float)) and math.isfinite(v) and (v > 0 if strict else v >= 0)
            if not ok:
                raise ValueError(
                    f"invalid parameter: `{name}` = {v!r} is outside {'(0' if strict else '[0'}, inf){unit}"
                )
        if residual not in (None, "pd", "slit2fnn", "t1fnn"):
            raise ValueError(f"invalid parameter: `residual` = {residual!r} is not one of pd, slit2fnn, t1fnn")
        self._mujoco = mujoco
        self.model = smj.load_model(model)
        m = self.model
        self.dt = smj._control_dt(m, control_dt)
        self.substeps = int(round(self.dt / m.opt.timestep))
        self.plant = smj.Plant(m, actuators)
        n = len(self.plant)
        ref = smj.Sines(m, 0.2, 2.0, actuators) if reference is None else reference
        self.t, self.q_ref, self.qd_ref, qdd = smj._reference(ref, n, self.dt, duration)
        smj._check_reference(self.plant, self.t, self.q_ref, self.qd_ref, qdd)
        defaults = smj._defaults(m, self.plant, self.q_ref, self.qd_ref, qdd, self.dt, None)
        given = dict(settings or {})
        self.residual = residual
        self._settings = given
        self._defaults = defaults
        if residual == "pd":
            self.kp = smj._per_joint("kp", given.get("kp", defaults["kp"]), n)
            self.kd = smj._per_joint("kd", given.get("kd", defaults["kd"]), n)
        elif residual is not None:
            s = smj.learning_settings(defaults, given)
            self._learning = s
            Joints(n, residual, **s)  # checked now
        limits = self.plant.torque_limits()
        self.limits = np.where(np.isfinite(limits), limits, float(action_limit))
        self.normalize_action = bool(normalize_action)
        self.torque_weight = float(torque_weight)
        self.init_noise = float(init_noise)
        self.render_mode = None
        self.metadata = dict(self.metadata, render_fps=round(1.0 / self.dt))
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(6 * n,), dtype=np.float64)
        bound = np.ones(n) if self.normalize_action else self.limits
        self.action_space = spaces.Box(-bound, bound, shape=(n,), dtype=np.float64)
        self.data = mujoco.MjData(m)
        self._k = 0
        self._ended: Optional[str] = None
        self._joints: Any = None
        self._sat = np.zeros(n, dtype=bool)
        self._warnings: List[str] = []
        self._started = False

    def _observe(self) -> Any:
        d, p, k = self.data, self.plant, min(self._k, len(self.t) - 1)
        q, qd = np.array(d.qpos[p.qpos]), np.array(d.qvel[p.dof])
        qr, qdr = self.q_ref[k], self.qd_ref[k]
        return np.concatenate([q, qd, qr, qdr, qr - q, qdr - qd])

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[Any, Dict[str, Any]]:
        from .._native import Joints

        super().reset(seed=seed)
        if options:
            raise ValueError(f"invalid parameter: `options` = {options!r}: this environment takes none")
        mj, m, d, p = self._mujoco, self.model, self.data, self.plant
        mj.mj_resetData(m, d)
        noise = self.np_random.uniform(-self.init_noise, self.init_noise, len(p)) if self.init_noise else 0.0
        d.qpos[p.qpos] = self.q_ref[0] + noise
        d.qvel[p.dof] = self.qd_ref[0]
        mj.mj_forward(m, d)
        self._k = 0
        self._ended = None
        self._sat = np.zeros(len(p), dtype=bool)
        if self.residual in ("slit2fnn", "t1fnn"):
            self._joints = Joints(len(p), self.residual, **self._learning)
        self._started = True
        return self._observe(), {"t": 0.0}

    def step(self, action: Any) -> StepReturn:
        if not self._started:
            raise RuntimeError("call reset() before step()")
        if self._ended is not None:
            raise RuntimeError(f"the episode has ended ({self._ended}): call reset() before step()")
        n = len(self.plant)
        try:
            a = np.asarray(action, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise TypeError(f"`action` must be {n} joint torques, got {action!r}") from None
        if a.shape != (n,) or not np.all(np.isfinite(a)):
            raise ValueError(f"`action` must be {n} finite joint torques, got {np.asarray(action).tolist()!r}")
        bound = 1.0 if self.normalize_action else self.limits
        u = np.clip(a, -bound, bound) * (self.limits if self.normalize_action else 1.0)
        mj, m, d, p, k = self._mujoco, self.model, self.data, self.plant, self._k
        q, qd = np.array(d.qpos[p.qpos]), np.array(d.qvel[p.dof])
        tau = u.copy()
        if self.residual == "pd":
            tau += self.kp * (self.q_ref[k] - q) + self.kd * (self.qd_ref[k] - qd)
        elif self._joints is not None:
            tau += self._joints.step_states(q, qd, self.q_ref[k], self.qd_ref[k], self.dt, self._sat)[0]
        cmd = tau / p.gear
        ctrl = np.clip(cmd, p.ctrl_lo, p.ctrl_hi)
        self._sat = ctrl != cmd
        d.ctrl[p.actuators] = ctrl
        warnings: List[str] = []
        previous = mj.get_mju_user_warning()
        mj.set_mju_user_warning(warnings.append)
        try:
            mj.mj_step(m, d, self.substeps)
        finally:
            mj.set_mju_user_warning(previous)
        self._k = k + 1
        terminated = any("unstable" in w for w in warnings)
        obs = self._observe()
        e = obs[4 * n : 5 * n]
        reward = -float(e @ e) - self.torque_weight * float(u @ u)
        truncated = not terminated and self._k >= len(self.t)
        info: Dict[str, Any] = {"t": self._k * self.dt, "saturated": self._sat.copy()}
        if terminated:
            self._ended = f"terminated at t = {self._k * self.dt:.3f} s: MuJoCo found the state non-finite"
            info["reason"] = "unstable"
            obs = np.nan_to_num(obs, nan=0.0, posinf=0.0, neginf=0.0)
        elif truncated:
            self._ended = f"truncated at the reference's end, t = {self._k * self.dt:.3f} s"
        return obs, reward, terminated, truncated, info

    def render(self) -> None:
        """Nothing: the environment does not render (``render_mode`` None)."""
        return None


gymnasium.register(id=ENV_ID, entry_point="slit2fnn.envs.mujoco_tracking:MujocoTrackingEnv")
