"""Your own robot: SLIT2FNN and its baselines on any MuJoCo model
(``pip install "slit2fnn[mujoco]"``).

:func:`track` runs the closed loop on a model's actuated hinge and slide
joints driven by ``motor`` actuators (torque = ctrl × gear): the controller
sees the joints' angles and rates, its torques go out through the gears
into ``ctrl``, clipped to ``ctrlrange`` (the clipping is reported to the
learning laws as saturation). Joints no chosen actuator drives move with the
physics. :func:`compare` runs several controllers on one reference and gives
the table. ``docs/YOUR_ROBOT.md`` shows both on models no one on the project
wrote.

Default gains and network settings come from the model and the reference
(:func:`default_settings`, ``docs/MODEL.md`` "Scaling to another robot"):
``kp = M ω²``, ``kd = 2 M ω`` with ``M`` each joint's inertia at the start
and ``ω`` the bandwidth; the MFs of ``e`` sized to the error that PD leaves
for the reference's inverse-dynamics torque, and ``β`` to that torque per
second.
"""

from __future__ import annotations

import copy
import hashlib
import math
import os
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import mujoco
import numpy as np
import numpy.typing as npt

from . import _mujoco_log, _native
from ._metrics import after_takeover
from ._native import Joints

FloatArray = npt.NDArray[np.float64]
Model = Union[str, "os.PathLike[str]", "mujoco.MjModel"]
Reference = Union[Callable[[float], Tuple[Any, Any, Any]], npt.ArrayLike]

#: The built-in controllers of :func:`track`.
CONTROLLERS = ("pd", "pid", "slit2fnn", "t1fnn", "computed_torque")

#: Default closed-loop bandwidth, rad/s: at most this, and at most a tenth
#: of the control rate (a sampled PD stays well inside its stability bound).
BANDWIDTH = 20.0

#: The time over which the network may learn the reference's torque, s:
#: ``β`` is that torque divided by it.
LEARN_TIME_S = 1.0

_MOTOR = (int(mujoco.mjtGain.mjGAIN_FIXED), int(mujoco.mjtBias.mjBIAS_NONE), int(mujoco.mjtDyn.mjDYN_NONE))
_JOINT_KINDS = {int(mujoco.mjtJoint.mjJNT_HINGE): "hinge", int(mujoco.mjtJoint.mjJNT_SLIDE): "slide"}
_JOINT_NAMES = {
    int(mujoco.mjtJoint.mjJNT_FREE): "free",
    int(mujoco.mjtJoint.mjJNT_BALL): "ball",
    **_JOINT_KINDS,
}


class Plant:
    """A MuJoCo model's controlled joints: which actuators, their joints,
    gears and control ranges, read once (see :func:`plant`)."""

    def __init__(self, model: "mujoco.MjModel", actuators: Optional[Sequence[Union[int, str]]] = None) -> None:
        self.model = model
        m = model
        if m.nu == 0:
            raise ValueError("the model has no actuators: track drives motor actuators on hinge or slide joints")
        chosen = list(range(m.nu)) if actuators is None else [self._actuator(a) for a in actuators]
        if not chosen:
            raise ValueError("actuators=[]: name at least one actuator")
        if len(set(chosen)) != len(chosen):
            raise ValueError(f"actuators={list(actuators or [])!r} names an actuator twice")
        self.actuators = np.array(chosen, dtype=np.intp)
        names, joints = [], []
        for a in chosen:
            name = self._name(mujoco.mjtObj.mjOBJ_ACTUATOR, a)
            if int(m.actuator_trntype[a]) != int(mujoco.mjtTrn.mjTRN_JOINT):
                raise ValueError(
                    f"actuator {name!r} does not drive a joint (transmission {int(m.actuator_trntype[a])})"
                )
            kind = (int(m.actuator_gaintype[a]), int(m.actuator_biastype[a]), int(m.actuator_dyntype[a]))
            if kind != _MOTOR or m.actuator_gainprm[a, 0] != 1.0:
                raise ValueError(
                    f"actuator {name!r} is not a motor (a position, velocity or filtered actuator): "
                    "track commands torques through motor actuators"
                )
            j = int(m.actuator_trnid[a, 0])
            jt = int(m.jnt_type[j])
            if jt not in _JOINT_KINDS:
                jname = self._name(mujoco.mjtObj.mjOBJ_JOINT, j)
                raise ValueError(
                    f"actuator {name!r} drives joint {jname!r}, a {_JOINT_NAMES.get(jt, str(jt))} joint: "
                    "hinge and slide joints are allowed"
                )
            if j in joints:
                raise ValueError(f"actuator {name!r} drives a joint another chosen actuator drives")
            names.append(name)
            joints.append(j)
        self.names = names
        self.joint_names = [self._name(mujoco.mjtObj.mjOBJ_JOINT, j) for j in joints]
        self.joints = np.array(joints, dtype=np.intp)
        self.qpos = np.array([m.jnt_qposadr[j] for j in joints], dtype=np.intp)
        self.dof = np.array([m.jnt_dofadr[j] for j in joints], dtype=np.intp)
        self.gear = np.array([m.actuator_gear[a, 0] for a in chosen], dtype=np.float64)
        if np.any(self.gear == 0) or not np.all(np.isfinite(self.gear)):
            bad = names[int(np.flatnonzero((self.gear == 0) | ~np.isfinite(self.gear))[0])]
            raise ValueError(f"actuator {bad!r} has gear 0: no torque reaches its joint")
        limited = np.array([bool(m.actuator_ctrllimited[a]) for a in chosen])
        lo = np.where(limited, m.actuator_ctrlrange[chosen, 0], -np.inf)
        hi = np.where(limited, m.actuator_ctrlrange[chosen, 1], np.inf)
        self.ctrl_lo, self.ctrl_hi = lo.astype(np.float64), hi.astype(np.float64)
        jl = np.array([bool(m.jnt_limited[j]) for j in joints])
        self.range_lo = np.where(jl, m.jnt_range[joints, 0], -np.inf)
        self.range_hi = np.where(jl, m.jnt_range[joints, 1], np.inf)

    def __len__(self) -> int:
        return len(self.actuators)

    def _name(self, obj: Any, i: int) -> str:
        return mujoco.mj_id2name(self.model, obj, i) or f"#{i}"

    def _actuator(self, a: Union[int, str]) -> int:
        m = self.model
        if isinstance(a, (int, np.integer)) and not isinstance(a, bool):
            if not 0 <= int(a) < m.nu:
                raise ValueError(f"actuator index {a} is outside 0..{m.nu - 1}")
            return int(a)
        if isinstance(a, str):
            i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a)
            if i < 0:
                known = [self._name(mujoco.mjtObj.mjOBJ_ACTUATOR, k) for k in range(m.nu)]
                raise ValueError(f"no actuator named {a!r}: the model has {known}")
            return int(i)
        raise TypeError(f"actuators: {a!r} is neither a name nor an index")

    def torque_limits(self) -> FloatArray:
        """The largest torque each joint's actuator gives, N·m (inf where unlimited)."""
        return np.asarray(np.maximum(np.abs(self.ctrl_lo), np.abs(self.ctrl_hi)) * np.abs(self.gear))


class Sines:
    """A reference for a first run on any model: each controlled joint a
    sine of ``period`` (s) about the middle of its range (about 0 where it
    has none), of ``amplitude`` (rad or m) or 0.4 of its half-range,
    whichever is smaller, joint k a phase k/n of a turn behind the first.
    A function of time, and ``sample(t)`` for every time at once (what
    :func:`track` uses when a reference has it). Picklable (it runs on a
    Dask cluster)."""

    def __init__(
        self,
        model: Model,
        amplitude: float = 0.2,
        period: float = 2.0,
        actuators: Optional[Sequence[Union[int, str]]] = None,
    ) -> None:
        for name, v in (("amplitude", amplitude), ("period", period)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r} is outside (0, inf)")
        plant = Plant(load_model(model), actuators)
        lo, hi = plant.range_lo, plant.range_hi
        limited = np.isfinite(lo) & np.isfinite(hi)
        self.mid = np.zeros(len(plant))
        self.mid[limited] = (lo[limited] + hi[limited]) / 2
        self.amp = np.full(len(plant), float(amplitude))
        self.amp[limited] = np.minimum(amplitude, 0.4 * (hi[limited] - lo[limited]) / 2)
        self.w = 2 * np.pi / period
        self.phase = 2 * np.pi * np.arange(len(plant)) / len(plant)

    def __call__(self, t: float) -> Tuple[FloatArray, FloatArray, FloatArray]:
        q, qd, qdd = self.sample(np.array([t], dtype=np.float64))
        return q[0], qd[0], qdd[0]

    def sample(self, t: FloatArray) -> Tuple[FloatArray, FloatArray, FloatArray]:
        """(q, qd, qdd) at every time of ``t`` ((N,), s): (N, n) each."""
        ph = self.w * np.asarray(t, dtype=np.float64)[:, None] - self.phase
        s, c = np.sin(ph), np.cos(ph)
        return self.mid + self.amp * s, self.amp * self.w * c, -self.amp * self.w * self.w * s


def load_model(model: Model) -> "mujoco.MjModel":
    """An ``MjModel`` from a path, an MJCF string or an ``MjModel`` (a copy, so that a
    changed timestep or mass never reaches the caller's model)."""
    if isinstance(model, mujoco.MjModel):
        return copy.copy(model)
    if isinstance(model, str) and model.lstrip().startswith("<"):
        try:
            return mujoco.MjModel.from_xml_string(model)
        except ValueError as e:
            raise ValueError(f"the MJCF text does not load: {e}") from None
    if isinstance(model, (str, os.PathLike)):
        path = os.fspath(model)
        if not os.path.isfile(path):
            raise ValueError(f"model {path!r} is not a file")
        try:
            return mujoco.MjModel.from_xml_path(path)
        except ValueError as e:
            raise ValueError(f"model {path!r} does not load: {e}") from None
    raise TypeError(f"model must be a path, an MJCF string or a mujoco.MjModel, not {type(model).__name__}")


def model_source(model: Model) -> Tuple[str, Optional[str]]:
    """What ``model`` is, in a line (its path, a digest of its MJCF text,
    ``<MjModel>``), and its path when it is a file."""
    if isinstance(model, os.PathLike) or (isinstance(model, str) and not model.lstrip().startswith("<")):
        path = os.fspath(model)
        return path, path
    if isinstance(model, str):
        return "mjcf sha256 " + hashlib.sha256(model.encode()).hexdigest(), None
    return "<MjModel>", None


def _reference(
    reference: Reference, n: int, dt: float, duration: Optional[float]
) -> Tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(t, q, qd, qdd) at each control period, (N,) and (N, n) each."""
    if callable(reference):
        if duration is None:
            raise ValueError("a reference function needs duration= (s)")
        steps = _steps(duration, dt)
        t = _times(steps, dt)
        sample = getattr(reference, "sample", None)
        if callable(sample):
            # A reference that samples itself at every time in one call.
            q0, qd0, qdd0 = (np.asarray(x, dtype=np.float64) for x in sample(t))
            for name, got in (("q", q0), ("qd", qd0), ("qdd", qdd0)):
                if got.shape != (steps, n):
                    raise ValueError(
                        f"the reference's sample() gave {name} of shape {got.shape}, ({steps}, {n}) expected"
                    )
            return t, q0, qd0, qdd0
        q: FloatArray = np.empty((steps, n))
        qd: FloatArray = np.empty((steps, n))
        qdd: FloatArray = np.empty((steps, n))
        for k, tk in enumerate(t):
            out = reference(float(tk))
            if not (isinstance(out, (tuple, list)) and len(out) == 3):
                raise ValueError(f"the reference at t = {tk:g} s returned {out!r}: (q, qd, qdd) expected")
            for dst, v, name in zip((q, qd, qdd), out, ("q", "qd", "qdd")):
                row = np.asarray(v, dtype=np.float64).reshape(-1)
                if row.shape != (n,):
                    raise ValueError(
                        f"the reference's {name} at t = {tk:g} s has {row.size} values, one per joint expected ({n})"
                    )
                dst[k] = row
        return t, q, qd, qdd
    a: FloatArray = np.asarray(reference, dtype=np.float64)
    if a.ndim == 1 and n == 1:
        a = a[:, None]
    if a.ndim != 2 or a.shape[1] not in (n, n + 1) or a.shape[0] < 2:
        raise ValueError(
            f"the reference array has shape {a.shape}: (N, {n}) angles at the control period "
            f"or (N, {n + 1}) rows of time and angles expected, N ≥ 2"
        )
    if a.shape[1] == n + 1:
        times, angles = a[:, 0], a[:, 1:]
        if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
            raise ValueError("the reference's times (its first column) must be finite and increasing")
        end = float(times[-1] - times[0]) if duration is None else duration
        steps = _steps(end, dt)
        t = _times(steps, dt)
        if t[-1] > times[-1] - times[0] + 1e-9:
            raise ValueError(
                f"duration {end:g} s runs past the reference's last time ({times[-1] - times[0]:g} s after its first)"
            )
        q = np.column_stack([np.interp(t + times[0], times, angles[:, k]) for k in range(n)])
    else:
        steps = a.shape[0] if duration is None else _steps(duration, dt)
        if steps > a.shape[0]:
            raise ValueError(
                f"duration {duration:g} s needs {steps} reference rows at dt = {dt:g} s; the array has {a.shape[0]}"
            )
        t = _times(steps, dt)
        q = a[:steps]
    if not np.all(np.isfinite(q)):
        k, j = np.argwhere(~np.isfinite(q))[0]
        raise ValueError(f"the reference is not finite at t = {t[k]:g} s, joint {j}")
    qd = np.asarray(np.gradient(q, dt, axis=0), dtype=np.float64)
    qdd = np.asarray(np.gradient(qd, dt, axis=0), dtype=np.float64)
    return t, q, qd, qdd


def _times(steps: int, dt: float) -> FloatArray:
    """The control periods' times, s."""
    t: FloatArray = np.arange(steps, dtype=np.float64)
    t *= dt
    return t


def _steps(duration: float, dt: float) -> int:
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration = {duration!r} s is outside (0, inf)")
    steps = int(round(duration / dt))
    if steps < 2:
        raise ValueError(f"duration = {duration:g} s is under two control periods of {dt:g} s")
    if steps > 50_000_000:
        raise ValueError(f"duration = {duration:g} s is {steps} control periods, above 50,000,000")
    return steps


def _check_reference(plant: Plant, t: FloatArray, q: FloatArray, qd: FloatArray, qdd: FloatArray) -> None:
    for name, a in (("q", q), ("qd", qd), ("qdd", qdd)):
        bad = ~np.isfinite(a)
        if bad.any():
            k, j = np.argwhere(bad)[0]
            raise ValueError(f"the reference's {name} is not finite at t = {t[k]:g} s, joint {plant.joint_names[j]!r}")
    out = (q < plant.range_lo) | (q > plant.range_hi)
    if out.any():
        k, j = np.argwhere(out)[0]
        raise ValueError(
            f"the reference leaves joint {plant.joint_names[j]!r}'s range "
            f"[{plant.range_lo[j]:g}, {plant.range_hi[j]:g}] at t = {t[k]:g} s (q = {q[k, j]:g})"
        )


def _inverse(
    m: "mujoco.MjModel", d: "mujoco.MjData", plant: Plant, q: FloatArray, qd: FloatArray, qdd: FloatArray
) -> FloatArray:
    """MuJoCo's inverse dynamics at the controlled joints' (q, qd, qdd), the
    other joints at rest where ``d`` holds them: the torques, N·m."""
    d.qpos[plant.qpos] = q
    d.qvel[:] = 0.0
    d.qvel[plant.dof] = qd
    d.qacc[:] = 0.0
    d.qacc[plant.dof] = qdd
    mujoco.mj_inverse(m, d)
    out: FloatArray = np.array(d.qfrc_inverse[plant.dof], dtype=np.float64)
    return out


def default_settings(
    model: Model,
    reference: Reference,
    *,
    actuators: Optional[Sequence[Union[int, str]]] = None,
    control_dt: Optional[float] = None,
    duration: Optional[float] = None,
    bandwidth: Optional[float] = None,
) -> Dict[str, List[float]]:
    """Per-joint gains and network settings for a robot and a reference
    (``docs/MODEL.md``, "Scaling to another robot"): ``kp = M ω²``,
    ``kd = 2 M ω`` (critically damped, ``M`` the joint's inertia at the
    reference's start, armature included), ``c0_e`` the error PD leaves for
    the largest inverse-dynamics torque ``τ*`` along the reference
    (``τ*/kp``), ``c0_de = ω c0_e``, ``β = τ* / LEARN_TIME_S``, and
    ``f_max`` twice the actuator's torque limit (or ``4 τ*`` unlimited)."""
    m = load_model(model)
    dt = _control_dt(m, control_dt)
    plant = Plant(m, actuators)
    t, q, qd, qdd = _reference(reference, len(plant), dt, duration)
    return _defaults(m, plant, q, qd, qdd, dt, bandwidth)


def _mass_matrix(m: "mujoco.MjModel", d: "mujoco.MjData") -> FloatArray:
    """The dense joint-space inertia matrix at ``d``'s state (``mj_forward`` run)."""
    full = np.zeros((m.nv, m.nv))
    if hasattr(d, "qM"):
        mujoco.mj_fullM(m, full, d.qM)  # MuJoCo 3
    else:
        mujoco.mj_fullM(m, d, full)  # MuJoCo 4
    return full


def _control_dt(m: "mujoco.MjModel", control_dt: Optional[float]) -> float:
    if control_dt is None:
        return float(m.opt.timestep)
    if not (isinstance(control_dt, (int, float)) and math.isfinite(control_dt) and control_dt > 0):
        raise ValueError(f"control_dt = {control_dt!r} s is outside (0, inf)")
    sub = control_dt / m.opt.timestep
    if abs(sub - round(sub)) > 1e-6 * sub or round(sub) < 1:
        raise ValueError(
            f"control_dt = {control_dt:g} s is not a whole number of the model's timesteps ({m.opt.timestep:g} s)"
        )
    return float(control_dt)


def _defaults(
    m: "mujoco.MjModel",
    plant: Plant,
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
    dt: float,
    bandwidth: Optional[float],
) -> Dict[str, List[float]]:
    w = min(BANDWIDTH, 0.1 / dt) if bandwidth is None else float(bandwidth)
    if not (math.isfinite(w) and w > 0):
        raise ValueError(f"bandwidth = {bandwidth!r} rad/s is outside (0, inf)")
    d = mujoco.MjData(m)
    d.qpos[plant.qpos] = q[0]
    mujoco.mj_forward(m, d)
    full = _mass_matrix(m, d)
    inertia = np.maximum(np.diag(full)[plant.dof], 1e-9)
    kp, kd = inertia * w * w, 2.0 * inertia * w
    # The largest inverse-dynamics torque along the reference (about 200
    # samples of it: a default needs its size, not its exact peak).
    stride = max(1, len(q) // 200)
    tau = np.array([_inverse(m, d, plant, q[k], qd[k], qdd[k]) for k in range(0, len(q), stride)])
    peak = np.maximum(np.abs(tau).max(axis=0), 1e-3 * kp * 1e-3 + 1e-9)
    c0_e = np.maximum(peak / kp, 1e-4)
    limit = plant.torque_limits()
    f_max = np.where(np.isfinite(limit), 2.0 * limit, 4.0 * peak)
    return {
        "kp": kp.tolist(),
        "kd": kd.tolist(),
        "c0_e": c0_e.tolist(),
        "c0_de": (w * c0_e).tolist(),
        "beta": (peak / LEARN_TIME_S).tolist(),
        "f_max": f_max.tolist(),
    }


def learning_settings(defaults: Mapping[str, Any], settings: Mapping[str, Any]) -> Dict[str, Any]:
    """A learning controller's keyword arguments: ``defaults`` (as
    :func:`default_settings` gives them) under the user's ``settings``,
    ``f_max`` going into ``guards``."""
    s: Dict[str, Any] = {k: v for k, v in defaults.items() if k != "f_max"}
    s.update({k: v for k, v in settings.items() if k != "guards"})
    s["guards"] = {"f_max": defaults["f_max"], **dict(settings.get("guards", {}))}
    return s


def default_ki(kp: Any, kd: Any) -> FloatArray:
    """PID's default ``K_I`` per joint, N·m/(rad·s): the integral's corner a
    tenth of ``K_P/K_D``'s, ``K_I = K_P² / (10 K_D)``."""
    kp, kd = np.asarray(kp, dtype=np.float64), np.asarray(kd, dtype=np.float64)
    out: FloatArray = kp * (kp / np.maximum(kd, 1e-12)) / 10.0
    return out


def _per_joint(name: str, v: Any, n: int) -> FloatArray:
    a = np.asarray(v, dtype=np.float64)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,):
        raise ValueError(f"`{name}` has {a.size} values, one per joint expected ({n})")
    if not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError(f"`{name}` = {a.tolist()} is outside [0, inf)")
    return a


#: The settings of the PD, PID and computed-torque controllers.
_FEEDBACK_KEYS = ("kp", "kd", "ki", "integral_limit_nm")

#: What a Python step returns: (tau, tau_pd, tau_nn), N·m, one per joint.
Torques = Tuple[FloatArray, FloatArray, FloatArray]


class _Loop:
    """What :func:`track` hands the native loop: the controller's name and
    per-joint settings (pd, pid, slit2fnn, t1fnn, stepped in Rust), or a
    Python function ``(e, de, saturated) -> torques`` (computed torque, a
    user's controller) that reads the rest of the state from ``data``."""

    def __init__(
        self,
        m: "mujoco.MjModel",
        d: "mujoco.MjData",
        plant: Plant,
        controller: Any,
        defaults: Callable[[], Mapping[str, Any]],
        settings: Mapping[str, Any],
        model_scale: float,
        ref: Tuple[FloatArray, FloatArray, FloatArray, FloatArray],
        dt: float,
    ) -> None:
        self.plant, self.dt, self.data = plant, dt, d
        self.t, self.q_ref, self.qd_ref, self.qdd_ref = ref
        self.k = 0
        self.learns = controller in ("slit2fnn", "t1fnn")
        self.settings: Dict[str, Any] = {}
        self.native: Any = None
        n = len(plant)
        if isinstance(controller, str) and controller not in CONTROLLERS:
            raise ValueError(f"controller {controller!r}: allowed are {', '.join(CONTROLLERS)}, or your own object")
        if self.learns:
            s = learning_settings(defaults(), settings)
            # Checked here, with Joints' messages, before the native loop
            # takes the same settings.
            Joints(n, str(controller), **s)
            self.name, self.native, self.settings = str(controller), str(controller), s
            return
        if isinstance(controller, str):
            unknown = sorted(set(settings) - set(_FEEDBACK_KEYS))
            if unknown:
                raise ValueError(f"controller {controller!r} takes {list(_FEEDBACK_KEYS)}, not {unknown}")

        # The defaults (an inverse-dynamics pass along the reference) only
        # where a built-in controller needs them; a gain given is checked
        # whatever the controller.
        def gain(name: str) -> FloatArray:
            if name in settings or not isinstance(controller, str):
                return _per_joint(name, settings.get(name, 0.0), n)
            return _per_joint(name, defaults()[name], n)

        self.kp, self.kd = gain("kp"), gain("kd")
        if controller in ("pd", "pid"):
            ki: Any = 0.0
            limit: Any = 0.0
            if controller == "pid":
                ki = settings.get("ki", default_ki(self.kp, self.kd))
                lim = plant.torque_limits()
                limit = settings.get("integral_limit_nm", np.where(np.isfinite(lim), lim, 1e6))
            self.settings = {
                "kp": self.kp.tolist(),
                "kd": self.kd.tolist(),
                "ki": _per_joint("ki", ki, n).tolist(),
                "integral_limit_nm": _per_joint("integral_limit_nm", limit, n).tolist(),
            }
            self.name, self.native = str(controller), str(controller)
        elif controller == "computed_torque":
            if m.neq > 0:
                raise ValueError(
                    f"computed_torque uses mj_inverse, whose torques on a model with equality constraints "
                    f"(this one has {m.neq}: a closed chain, a weld) include the constraints' own forces; "
                    "it takes models without them"
                )
            self.model = load_model(m)
            if model_scale != 1.0:
                self.model.body_mass[:] = self.model.body_mass * model_scale
                self.model.body_inertia[:] = self.model.body_inertia * model_scale
            self.scratch = mujoco.MjData(self.model)
            self.name, self.native = "computed_torque", self._computed_torque
        else:
            user = controller.step if hasattr(controller, "step") else controller
            if not callable(user):
                raise TypeError(f"controller {controller!r} is neither a name, an object with step(), nor a function")
            self.user = user
            self.name = getattr(controller, "__name__", type(controller).__name__)
            self.native = self._user

    def _state(self) -> Tuple[int, FloatArray, FloatArray]:
        k = self.k
        self.k += 1
        d, p = self.data, self.plant
        return k, np.array(d.qpos[p.qpos]), np.array(d.qvel[p.dof])

    def _computed_torque(self, e: List[float], de: List[float], sat: List[bool]) -> Torques:
        k, q, qd = self._state()
        fb = self.kp * np.asarray(e) + self.kd * np.asarray(de)
        # The whole measured state, and the other joints' accelerations as
        # the last step left them (objects, a closed chain's passive joints).
        live, scratch = self.data, self.scratch
        scratch.qpos[:] = live.qpos
        scratch.qvel[:] = live.qvel
        scratch.qacc[:] = live.qacc
        scratch.qacc[self.plant.dof] = self.qdd_ref[k] + fb
        mujoco.mj_inverse(self.model, scratch)
        model = np.array(scratch.qfrc_inverse[self.plant.dof], dtype=np.float64)
        # τ = τ_PD − τ_NN with the model's part as −τ_NN (the CLI's convention).
        return model, fb, fb - model

    def _user(self, e: List[float], de: List[float], sat: List[bool]) -> Torques:
        k, q, qd = self._state()
        t = float(self.t[k])
        out = np.asarray(self.user(t, q, qd, self.q_ref[k], self.qd_ref[k], self.qdd_ref[k]), dtype=np.float64)
        if out.size not in (1, q.size):
            raise ValueError(
                f"controller {self.name!r} returned {out.size} torques at t = {t:g} s, one per joint expected ({q.size})"
            )
        tau = np.broadcast_to(out.reshape(-1), q.shape).astype(np.float64)
        if not np.all(np.isfinite(tau)):
            j = int(np.flatnonzero(~np.isfinite(tau))[0])
            raise ValueError(
                f"controller {self.name!r} returned a non-finite torque at t = {t:g} s, "
                f"joint {self.plant.joint_names[j]!r}"
            )
        return tau, tau, np.zeros_like(tau)


_BAD_STATE = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQVEL, mujoco.mjtWarning.mjWARN_BADQPOS)


def _unstable(m: "mujoco.MjModel", d: "mujoco.MjData", plant: Plant, t: float, tau: FloatArray) -> str:
    """The line for a state MuJoCo found non-finite during the step at ``t``."""
    joint = None
    for w in _BAD_STATE:
        stat = d.warning[int(w)]
        if stat.number > 0:
            index = int(stat.lastinfo)
            # BADQPOS reports a qpos index, the others a dof index.
            if w == mujoco.mjtWarning.mjWARN_BADQPOS:
                jid = int(np.searchsorted(m.jnt_qposadr, index, side="right") - 1) if m.njnt else -1
            else:
                jid = int(m.dof_jntid[index]) if 0 <= index < m.nv else -1
            if jid >= 0:
                joint = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, jid) or f"#{jid}"
                break
    if joint is None:
        joint = plant.joint_names[int(np.argmax(np.abs(tau)))]
    return (
        f"the state became non-finite at t = {t:g} s, joint {joint!r}: the closed loop is unstable here "
        "(lower gains, a smaller bandwidth or a shorter control_dt keep it stable)"
    )


def _result(loop: _Loop, t: FloatArray, arrays: Dict[str, Any]) -> Dict[str, Any]:
    e = arrays["q_ref"] - arrays["q"]
    rmse = np.sqrt((e**2).mean(axis=0))
    learns = loop.learns
    found = arrays.pop("takeover_s")
    takeover = found if learns else [None] * e.shape[1]
    done = [x for x in takeover if x is not None]
    overall = max(done) if learns and len(done) == len(takeover) else None
    # After the takeover: from the last joint's.
    rmse_after, start = after_takeover(t, e, overall)
    out: Dict[str, Any] = {
        "controller": loop.name,
        "joints": list(loop.plant.joint_names),
        "actuators": list(loop.plant.names),
        "dt": loop.dt,
        "rmse_rad": rmse,
        "rmse_mean_rad": float(rmse.mean()),
        "rmse_after_takeover_rad": rmse_after,
        "rmse_after_takeover_mean_rad": float(rmse_after.mean()),
        "after_s": float(start),
        "max_abs_error_rad": np.abs(e).max(axis=0),
        "takeover_s": takeover,
        "takeover_overall_s": overall,
        "saturated_fraction": arrays["saturated"].mean(axis=0),
        "guard_counts": arrays.pop("guard_counts", None),
        "network_end": arrays.pop("network_end", None),
        "t": t,
    }
    out.update(arrays)
    return out


def track(
    model: Model,
    reference: Reference,
    controller: Any = "slit2fnn",
    *,
    duration: Optional[float] = None,
    actuators: Optional[Sequence[Union[int, str]]] = None,
    control_dt: Optional[float] = None,
    bandwidth: Optional[float] = None,
    model_scale: float = 1.0,
    start_on_reference: bool = True,
    initial: Optional[Callable[["mujoco.MjModel", "mujoco.MjData"], None]] = None,
    mcap: Optional[Union[str, "os.PathLike[str]"]] = None,
    log_compression: Optional[str] = None,
    **settings: Any,
) -> Dict[str, Any]:
    """The closed loop of ``controller`` on ``model``'s chosen actuators'
    joints along ``reference``; returns metrics and arrays.

    - ``model``: a path, an MJCF string or a ``mujoco.MjModel``.
    - ``reference``: a function ``t -> (q, qd, qdd)`` (needs ``duration``;
      an object whose ``sample(t)`` takes every time at once is sampled in
      one call),
      an ``(N, n)`` array of angles at the control period, or ``(N, 1 + n)``
      rows of time and angles (interpolated); rates of arrays by central
      differences.
    - ``controller``: ``"pd"``, ``"pid"``, ``"slit2fnn"``, ``"t1fnn"``,
      ``"computed_torque"`` (MuJoCo's ``mj_inverse`` on the model with its
      masses and inertias times ``model_scale``, plus PD), or your own
      object with ``step(t, q, qd, q_ref, qd_ref, qdd_ref) -> tau`` (or
      such a function), torques in N·m.
    - ``actuators``: which actuators (names or indices) the controller
      drives; the others get zero control. Default: all.
    - ``control_dt``: the control period, a whole number of the model's
      timesteps (default: one timestep).
    - ``start_on_reference``: the controlled joints start at the
      reference's first angles and rates (else at the model's ``qpos0``);
      ``initial(model, data)``, when given, then sets the rest of the state
      (a closed chain's other joints, objects).
    - ``settings``: per-joint gains and network settings (a number, or one
      per joint): ``kp``, ``kd``, ``ki`` and ``integral_limit_nm`` (pid),
      and every ``Slit2fnn`` keyword; those left out from
      :func:`default_settings`.
    - ``mcap``: a path for the run's MCAP log for Foxglove (``/joint_state``
      and ``/torque`` with one entry a joint, the applied torque and the
      saturation flags, ``/events``, and ``/robot``: a 3-D scene of the
      model's geoms as they moved and, translucent, at the reference),
      ``log_compression`` ``"none"``, ``"lz4"`` or ``"zstd"``. Written when
      the run ends, to a temporary file renamed over the path: a failed
      run leaves nothing there, an interrupted one the log of the periods
      it took.

    The result: ``rmse_rad`` and ``rmse_after_takeover_rad`` per joint (and
    their means), ``takeover_s``, ``saturated_fraction``, ``guard_counts``,
    and the arrays ``t``, ``q``, ``qd``, ``q_ref``, ``qd_ref``, ``tau``,
    ``tau_pd``, ``tau_nn``, ``ctrl``, ``saturated``, and MuJoCo's own
    warnings of the run (``mujoco_warnings``), and the call's and its
    control loop's wall times (``wall_time_s``, ``loop_wall_time_s``).
    Ctrl-C raises
    ``KeyboardInterrupt`` after the current step (the log, when asked for,
    written first).
    """
    call_start = time.perf_counter()
    m = load_model(model)
    dt = _control_dt(m, control_dt)
    substeps = int(round(dt / m.opt.timestep))
    plant = Plant(m, actuators)
    n = len(plant)
    t, q_ref, qd_ref, qdd_ref = _reference(reference, n, dt, duration)
    _check_reference(plant, t, q_ref, qd_ref, qdd_ref)
    if not (isinstance(model_scale, (int, float)) and math.isfinite(model_scale) and model_scale > 0):
        raise ValueError(f"model_scale = {model_scale!r} is outside (0, inf)")
    found: Dict[str, Any] = {}

    def defaults() -> Dict[str, Any]:
        if not found:
            found.update(_defaults(m, plant, q_ref, qd_ref, qdd_ref, dt, bandwidth))
        return found

    log: Optional[_mujoco_log.TrackLog] = None
    d = mujoco.MjData(m)
    loop = _Loop(m, d, plant, controller, defaults, settings, float(model_scale), (t, q_ref, qd_ref, qdd_ref), dt)
    if start_on_reference:
        d.qpos[plant.qpos] = q_ref[0]
        d.qvel[plant.dof] = qd_ref[0]
    if initial is not None:
        initial(m, d)
    mujoco.mj_forward(m, d)
    d.ctrl[:] = 0.0
    if mcap is not None:
        source, model_path = model_source(model)
        meta = _mujoco_log.metadata(loop.name, source, plant.names, dt, float(t[-1] + dt), loop.settings)
        log = _mujoco_log.TrackLog(mcap, m, plant.joint_names, dt, log_compression, model_path, meta)
    elif log_compression is not None:
        raise ValueError("log_compression= is for the log: give mcap= too")
    native = _native.JointLoop(
        loop.native,
        loop.settings,
        plant.gear.tolist(),
        plant.ctrl_lo.tolist(),
        plant.ctrl_hi.tolist(),
        dt,
        q_ref,
        qd_ref,
        d.qpos,
        d.qvel,
        d.ctrl,
        plant.qpos.tolist(),
        plant.dof.tolist(),
        plant.actuators.tolist(),
        plant.joint_names,
    )
    k = 0
    step, mj_step = native.step, mujoco.mj_step
    loop_start = time.perf_counter()
    # MuJoCo's own warnings (printed, and appended to MUJOCO_LOG.TXT in the
    # working folder) are kept for the one line below instead.
    warnings: List[str] = []
    kept: List[str] = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(warnings.append)
    frame = log.frame if log is not None else None
    try:
        # One native call and one mj_step a period: the controller, the
        # gears and the clipping (reported as saturation at the next
        # period) run in Rust on MuJoCo's own arrays
        # (delta_dyn::sim::JointLoop).
        while True:
            if frame is not None:
                frame(k, d.qpos)
            if not step():
                break
            mj_step(m, d, substeps)
            k += 1
            # MuJoCo warns, then resets the state, where it became
            # non-finite or huge ("... The simulation is unstable."): a
            # warning seen is one test of a list a period. Others (a full
            # contact buffer) are kept for the result.
            if warnings:
                if any("unstable" in w for w in warnings):
                    rec = native.finish()
                    raise FloatingPointError(_unstable(m, d, plant, float(t[k - 1]), rec["tau"][-1]))
                kept.extend(warnings)
                warnings.clear()
    except KeyboardInterrupt:
        if log is not None:
            _write_log(log, plant, loop, t, q_ref, qd_ref, native.finish(), kept, stopped=True)
        raise
    finally:
        mujoco.set_mju_user_warning(previous)
    loop_s = time.perf_counter() - loop_start
    arrays = native.finish()
    if log is not None:
        _write_log(log, plant, loop, t, q_ref, qd_ref, arrays, kept, stopped=False)
    arrays["q_ref"], arrays["qd_ref"] = q_ref, qd_ref
    arrays["loop_wall_time_s"] = loop_s
    arrays["wall_time_s"] = time.perf_counter() - call_start
    arrays["mujoco_warnings"] = kept
    return _result(loop, t, arrays)


def _write_log(
    log: _mujoco_log.TrackLog,
    plant: Plant,
    loop: _Loop,
    t: FloatArray,
    q_ref: FloatArray,
    qd_ref: FloatArray,
    arrays: Mapping[str, Any],
    warnings: Sequence[str],
    stopped: bool,
) -> None:
    """The log of the periods ``arrays`` holds (all, or those before a
    Ctrl-C)."""
    steps = len(arrays["q"])
    record = {k: arrays[k] for k in ("q", "qd", "tau", "tau_pd", "tau_nn", "ctrl", "saturated")}
    record.update(t=t[:steps], q_ref=q_ref[:steps], qd_ref=qd_ref[:steps])
    takeover = arrays["takeover_s"] if loop.learns else [None] * len(plant)
    t_end = float(t[steps - 1]) if steps else 0.0
    events = _mujoco_log.events(t_end, plant.joint_names, takeover, warnings, stopped)
    log.write(record, plant.gear, plant.qpos, events)


def compare(
    model: Model,
    controllers: Sequence[Any],
    reference: Reference,
    **options: Any,
) -> List[Dict[str, Any]]:
    """:func:`track` of each controller with the same ``options``: a row
    each (controller, mean RMSE, mean RMSE after the takeover, takeover,
    saturated fraction), the arrays left out."""
    if "mcap" in options:
        raise ValueError("compare runs several controllers into one table: log a run with track(..., mcap=...)")
    rows = []
    for c in controllers:
        r = track(model, reference, c, **options)
        rows.append(
            {
                "controller": r["controller"],
                "rmse_mean_mrad": 1e3 * r["rmse_mean_rad"],
                "rmse_after_takeover_mean_mrad": 1e3 * r["rmse_after_takeover_mean_rad"],
                "max_abs_error_mrad": 1e3 * float(np.max(r["max_abs_error_rad"])),
                "takeover_s": r["takeover_overall_s"],
                "saturated_fraction": float(np.mean(r["saturated_fraction"])),
            }
        )
    return rows
