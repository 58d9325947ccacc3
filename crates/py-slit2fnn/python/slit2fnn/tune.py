"""Tuning a controller for a robot: Optuna searches its settings, as
multiples of the robot's defaults, for the lowest tracking error
(``pip install optuna``; ``python -m slit2fnn.tune --help``).

The robot is a *target*: :class:`Delta` (the project's robot, a preset's
scenario through ``simulate``) or :class:`Mujoco` (any MuJoCo model
through ``slit2fnn.mujoco.track``). The searched settings are *scales* of
the target's defaults, so that one range fits every joint of an arm
whose joints differ by orders of magnitude (``PARAMS``)::

    import slit2fnn
    from slit2fnn.tune import Mujoco, tune

    best = tune(Mujoco("pusher.xml", reference, duration=6.0),
                {"kp_scale": (0.3, 3.0), "beta_scale": (0.1, 10.0), "mf_scale": (0.1, 10.0)},
                trials=40, storage="pusher.journal")

A study lives in its storage (an Optuna journal file, or any Optuna
storage URL such as ``sqlite:///tune.db``): run the same call again and it
resumes, counting the trials already done; a storage that holds a study of
the same name for another target, controller, objective or parameters is
refused, never mixed. With a Dask ``client``, each trial is a task.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
import os
import sys
import types
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from ._metrics import after_takeover

#: The settings a search may take, each a multiple of the target's default
#: (``*_scale``) or a value: what it sets.
PARAMS: Dict[str, str] = {
    "kp_scale": "K_P of every joint times this",
    "kd_scale": "K_D of every joint times this",
    "beta_scale": "the learning rate β times this (slit2fnn, t1fnn)",
    "mf_scale": "the MFs' initial base points c0_e and c0_de times this (slit2fnn, t1fnn)",
    "ki_scale": "K_I times this (pid)",
    "delta": "the sign smoothing δ, N·m (slit2fnn, t1fnn)",
    "alpha0_ratio": "the MFs' initial blurring as a fraction of c (slit2fnn, t1fnn)",
}

#: What a trial minimizes, per run (then over draws: ``aggregate``).
OBJECTIVES = ("rmse_after_takeover", "rmse", "max_error")

Range = Union[Tuple[float, float], Tuple[float, float, str]]


def _score(objective: str, t: np.ndarray, e: np.ndarray, takeover: Optional[float]) -> float:
    if objective == "rmse_after_takeover":
        return float(after_takeover(t, e, takeover)[0].mean())
    if objective == "rmse":
        return float(np.sqrt((e**2).mean(axis=0)).mean())
    return float(np.abs(e).max())


def _run_spec(**options: Any) -> Dict[str, Any]:
    """``slit2fnn.run_spec`` with names checked at run time (a target takes
    any preset or controller name the user gives, and says so if unknown)."""
    import slit2fnn

    spec: Callable[..., Dict[str, Any]] = slit2fnn.run_spec
    return spec(**options)


class Delta:
    """The project's Delta robot on a preset's scenario (``simulate``
    options in ``options``; draws override them, e.g. ``{"payload": 2.0}``)."""

    def __init__(self, preset: str = "sim3", controller: str = "slit2fnn", **options: Any) -> None:
        self.preset, self.controller, self.options = preset, controller, dict(options)
        # Checked now: a bad preset or option fails before any trial.
        self.spec = _run_spec(preset=preset, controller=controller, **options)

    def describe(self) -> Dict[str, Any]:
        return {"target": "delta", "preset": self.preset, "controller": self.controller, "options": self.options}

    def run(self, params: Mapping[str, float], draw: Mapping[str, Any], objective: str) -> float:
        import slit2fnn

        spec = _run_spec(preset=self.preset, controller=self.controller, **{**self.options, **draw})
        ctl = spec["controller"]
        cfg = ctl.get("it2fnn", ctl)
        for key, value in params.items():
            _apply(cfg, key, value)
        r = slit2fnn.simulate(spec)
        e = np.asarray(r["q_ref"]) - np.asarray(r["q"])
        return _score(objective, np.asarray(r["t"]), e, r.get("takeover_time_s"))


class Mujoco:
    """A MuJoCo model tracking a reference (``slit2fnn.mujoco.track``'s
    arguments; draws override them, e.g. ``{"model_scale": 1.2}``). The
    reference must be picklable (an array, or a module-level function) to
    run on a Dask cluster."""

    def __init__(self, model: Any, reference: Any, controller: str = "slit2fnn", **options: Any) -> None:
        from . import mujoco as smj

        if "mcap" in options:
            raise ValueError("a study runs many trials: log one run with slit2fnn.mujoco.track(..., mcap=...)")
        self.model, self.reference, self.controller, self.options = model, reference, controller, dict(options)
        m = smj.load_model(model)
        self.defaults = smj.default_settings(
            m,
            reference,
            **{k: v for k, v in options.items() if k in ("actuators", "control_dt", "duration", "bandwidth")},
        )

    def describe(self) -> Dict[str, Any]:
        """What a study of this target is: the model (its path, or a digest
        of its MJCF text), the reference, the controller and the options."""
        from . import mujoco as smj

        return {
            "target": "mujoco",
            "model": smj.model_source(self.model)[0],
            "reference": _fingerprint(self.reference),
            "controller": self.controller,
            "options": {k: v for k, v in self.options.items() if k != "initial"},
        }

    def run(self, params: Mapping[str, float], draw: Mapping[str, Any], objective: str) -> float:
        from . import mujoco as smj

        settings: Dict[str, Any] = {}
        d = self.defaults
        learns = self.controller in ("slit2fnn", "t1fnn")
        scale = {k: params.get(k, 1.0) for k in ("kp_scale", "kd_scale", "beta_scale", "mf_scale", "ki_scale")}
        settings["kp"] = (np.asarray(d["kp"]) * scale["kp_scale"]).tolist()
        settings["kd"] = (np.asarray(d["kd"]) * scale["kd_scale"]).tolist()
        if learns:
            settings["beta"] = (np.asarray(d["beta"]) * scale["beta_scale"]).tolist()
            settings["c0_e"] = (np.asarray(d["c0_e"]) * scale["mf_scale"]).tolist()
            settings["c0_de"] = (np.asarray(d["c0_de"]) * scale["mf_scale"]).tolist()
            for key in ("delta", "alpha0_ratio"):
                if key in params:
                    settings[key] = params[key]
        elif self.controller == "pid" and "ki_scale" in params:
            kp, kd = np.asarray(settings["kp"]), np.asarray(settings["kd"])
            settings["ki"] = (smj.default_ki(kp, kd) * scale["ki_scale"]).tolist()
        r = smj.track(self.model, self.reference, self.controller, **{**self.options, **draw}, **settings)
        return _score(objective, r["t"], r["q_ref"] - r["q"], r["takeover_overall_s"])


def _fingerprint(reference: Any) -> str:
    """A reference, as a study's identity keeps it: an array's digest, a
    ``Sines``' sines, a function's name."""
    if callable(reference) and hasattr(reference, "sample") and hasattr(reference, "amp"):
        return (
            f"Sines mid {np.asarray(reference.mid).tolist()} amp {np.asarray(reference.amp).tolist()} w {reference.w}"
        )
    if callable(reference):
        return f"function {getattr(reference, '__module__', '?')}.{getattr(reference, '__qualname__', type(reference).__name__)}"
    a = np.ascontiguousarray(np.asarray(reference, dtype=np.float64))
    return f"array {a.shape} sha256 {hashlib.sha256(a.tobytes()).hexdigest()}"


def _apply(cfg: Dict[str, Any], key: str, value: float) -> None:
    """A Delta controller's configuration (its ``it2fnn`` part, or a PD's or
    PID's gains) with one searched setting applied."""
    scaled = {
        "kp_scale": ("kp",),
        "kd_scale": ("kd",),
        "beta_scale": ("beta",),
        "mf_scale": ("c0_e", "c0_de"),
        "ki_scale": ("ki",),
    }
    if key in scaled:
        for field in scaled[key]:
            if field not in cfg:
                raise ValueError(f"`{key}`: this controller has no `{field}`")
            cfg[field] = cfg[field] * value
    else:
        if key not in cfg:
            raise ValueError(f"`{key}`: this controller has no such setting")
        cfg[key] = value


def _check(params: Mapping[str, Range], controller: str) -> Dict[str, Tuple[float, float, bool]]:
    if not params:
        raise ValueError(f"params is empty: name at least one of {', '.join(PARAMS)}")
    out = {}
    learning_only = {"beta_scale", "mf_scale", "delta", "alpha0_ratio"}
    for name, rng in params.items():
        if name not in PARAMS:
            raise ValueError(f"unknown tuning parameter {name!r}: allowed are {', '.join(PARAMS)}")
        if name in learning_only and controller not in ("slit2fnn", "t1fnn"):
            raise ValueError(
                f"tuning parameter {name!r} needs a learning controller (slit2fnn, t1fnn), not {controller}"
            )
        if name == "ki_scale" and controller != "pid":
            raise ValueError(f"tuning parameter 'ki_scale' needs controller 'pid', not {controller}")
        if not (isinstance(rng, (tuple, list)) and len(rng) in (2, 3)):
            raise ValueError(f"{name}: a range (low, high) or (low, high, 'log') expected, got {rng!r}")
        lo, hi = float(rng[0]), float(rng[1])
        log = len(rng) == 3 and rng[2] == "log"
        if len(rng) == 3 and rng[2] not in ("log", "linear"):
            raise ValueError(f"{name}: the third element is 'log' or 'linear', not {rng[2]!r}")
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise ValueError(f"{name} = ({lo:g}, {hi:g}) is an empty range: low < high, both finite")
        if (log or name.endswith("_scale")) and lo <= 0:
            raise ValueError(f"{name} = ({lo:g}, {hi:g}): a scale or log range needs low > 0")
        out[name] = (lo, hi, log)
    return out


def _trial_value(
    target: Any, params: Dict[str, float], draws: List[Dict[str, Any]], objective: str, aggregate: str
) -> float:
    values = [target.run(params, draw, objective) for draw in draws]
    value = max(values) if aggregate == "worst" else float(np.mean(values))
    return value if math.isfinite(value) else float("inf")


def tune(
    target: Union[Delta, "Mujoco"],
    params: Mapping[str, Range],
    *,
    trials: int = 40,
    storage: Optional[Union[str, "os.PathLike[str]"]] = None,
    study_name: str = "slit2fnn",
    seed: int = 0,
    objective: str = "rmse_after_takeover",
    draws: Optional[Sequence[Mapping[str, Any]]] = None,
    aggregate: str = "mean",
    client: Any = None,
    progress: Optional[Callable[[int, float, Dict[str, float]], None]] = None,
) -> Dict[str, Any]:
    """Searches ``params`` (name → ``(low, high)`` or ``(low, high, "log")``;
    names in ``PARAMS``) for the lowest ``objective`` of ``target``, over
    ``draws`` (option overrides, a Monte Carlo of payloads or model scales:
    their ``aggregate``, "mean" or "worst"). Runs trials until the study
    holds ``trials`` finished ones (a resumed study counts its own).

    Returns the best ``params`` and ``value``, the ``default`` value (every
    scale 1: the defaults, the study's first trial; None if a stopped study
    holds enough trials without it), the number of
    ``trials`` done, and the ``study`` (an ``optuna.Study``).
    """
    import optuna

    if objective not in OBJECTIVES:
        raise ValueError(f"objective {objective!r}: allowed are {', '.join(OBJECTIVES)}")
    if aggregate not in ("mean", "worst"):
        raise ValueError(f"aggregate {aggregate!r}: allowed are 'mean' and 'worst'")
    if not (isinstance(trials, int) and 1 <= trials <= 100_000):
        raise ValueError(f"trials = {trials!r} is outside 1..=100000")
    ranges = _check(params, getattr(target, "controller", "slit2fnn"))
    draw_list = [dict(d) for d in (draws or [{}])]
    identity = json.dumps(
        {
            "target": target.describe(),
            "params": {k: list(v) for k, v in ranges.items()},
            "objective": objective,
            "aggregate": aggregate,
            "draws": draw_list,
        },
        sort_keys=True,
        default=str,
    )
    store = _storage(storage)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        study_name=study_name,
        storage=store,
        load_if_exists=True,
        direction="minimize",
        sampler=optuna.samplers.TPESampler(seed=seed),
    )
    held = study.user_attrs.get("slit2fnn")
    if held is None:
        if study.trials:
            raise ValueError(f"the storage's study {study_name!r} was not made by slit2fnn.tune: refused, not mixed")
        study.set_user_attr("slit2fnn", identity)
    elif held != identity:
        raise ValueError(
            f"the storage's study {study_name!r} is of another target, parameters, objective or draws: "
            "refused, not mixed (give another study_name or storage)"
        )
    complete = optuna.trial.TrialState.COMPLETE
    # The defaults first: the figure every tuned value is compared with
    # (again on a resumed study whose first trial was stopped).
    default = {k: (1.0 if k.endswith("_scale") else _middle(v)) for k, v in ranges.items()}
    waiting = optuna.trial.TrialState.WAITING
    if not any(t.params == default and t.state in (complete, waiting) for t in study.trials):
        study.enqueue_trial(default)

    def suggest(trial: Any) -> Dict[str, float]:
        return {k: trial.suggest_float(k, lo, hi, log=log) for k, (lo, hi, log) in ranges.items()}

    def done() -> int:
        return sum(1 for t in study.trials if t.state == complete)

    def tell(trial: Any, p: Dict[str, float], run: Callable[[], float]) -> None:
        try:
            value = run()
        except (ValueError, FloatingPointError) as e:
            # A setting that makes the loop unstable is a bad trial, not the end.
            trial.set_user_attr("error", str(e))
            value = float("inf")
        except BaseException:
            # Stopped (Ctrl-C): the trial is marked failed, not left running,
            # and a resumed study runs its settings again if they were the
            # defaults.
            study.tell(trial, state=optuna.trial.TrialState.FAIL)
            raise
        study.tell(trial, value)
        if progress is not None:
            progress(done(), value, p)

    while done() < trials:
        if client is None:
            trial = study.ask()
            p = suggest(trial)
            tell(trial, p, functools.partial(_trial_value, target, p, draw_list, objective, aggregate))
        else:
            batch = min(trials - done(), max(1, len(client.scheduler_info().get("workers", {})) or 1))
            asked = [study.ask() for _ in range(batch)]
            ps = [suggest(t) for t in asked]
            futures = [client.submit(_trial_value, target, p, draw_list, objective, aggregate, pure=False) for p in ps]
            for trial, p, f in zip(asked, ps, futures):
                tell(trial, p, f.result)
    first = next((t for t in study.trials if t.state == complete and t.params == default), None)
    return {
        "params": dict(study.best_params),
        "value": float(study.best_value),
        "default": None if first is None or first.value is None else float(first.value),
        "default_params": dict(default),
        "trials": done(),
        "study": study,
    }


def _middle(rng: Tuple[float, float, bool]) -> float:
    lo, hi, log = rng
    return math.sqrt(lo * hi) if log else (lo + hi) / 2


def _storage(storage: Optional[Union[str, "os.PathLike[str]"]]) -> Any:
    """An Optuna storage: None (in memory), a URL, or a journal file path."""
    if storage is None:
        return None
    s = os.fspath(storage)
    if "://" in s:
        return s
    if os.path.exists(s) and not os.path.isfile(s):
        raise ValueError(f"storage {s!r} is not a regular file")
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend

    return JournalStorage(JournalFileBackend(s))


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``python -m slit2fnn.tune``: tune on the Delta's presets or a MuJoCo
    model with a sine reference per joint."""
    import argparse

    p = argparse.ArgumentParser(prog="python -m slit2fnn.tune", description=__doc__.split("\n\n")[0])
    p.add_argument("--preset", help="tune on the Delta's preset scenario (sim1, sim3, ...)")
    p.add_argument("--model", help="tune on this MuJoCo model (MJCF path); the reference is a sine per joint")
    p.add_argument("--amplitude", type=float, default=0.2, help="the sine's amplitude, rad (MuJoCo) [0.2]")
    p.add_argument("--period", type=float, default=2.0, help="the sine's period, s (MuJoCo) [2]")
    p.add_argument("--duration", type=float, default=6.0, help="run length, s (MuJoCo) [6]")
    p.add_argument("--controller", default="slit2fnn", help="the controller to tune [slit2fnn]")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=LOW:HIGH[:log]",
        help=f"a setting and its range; names: {', '.join(PARAMS)}",
    )
    p.add_argument("--trials", type=int, default=40, help="finished trials the study should hold [40]")
    p.add_argument("--storage", help="an Optuna journal file or storage URL: resumable")
    p.add_argument("--study", default="slit2fnn", help="the study's name in the storage [slit2fnn]")
    p.add_argument("--objective", default="rmse_after_takeover", choices=OBJECTIVES)
    p.add_argument("--seed", type=int, default=0)
    a = p.parse_args(argv)
    try:
        if (a.preset is None) == (a.model is None):
            raise ValueError("give exactly one of --preset and --model")
        params: Dict[str, Range] = {}
        for spec in a.param:
            name, _, rng = spec.partition("=")
            parts = rng.split(":")
            if len(parts) not in (2, 3):
                raise ValueError(f"--param {spec!r}: NAME=LOW:HIGH or NAME=LOW:HIGH:log expected")
            try:
                lo, hi = float(parts[0]), float(parts[1])
            except ValueError:
                raise ValueError(f"--param {spec!r}: LOW and HIGH must be numbers") from None
            params[name] = (lo, hi, parts[2]) if len(parts) == 3 else (lo, hi)
        target: Union[Delta, Mujoco]
        if a.preset is not None:
            target = Delta(a.preset, a.controller)
        else:
            from .mujoco import Sines

            target = Mujoco(a.model, Sines(a.model, a.amplitude, a.period), a.controller, duration=a.duration)
        r = tune(
            target,
            params,
            trials=a.trials,
            storage=a.storage,
            study_name=a.study,
            seed=a.seed,
            objective=a.objective,
            progress=lambda n, v, ps: print(f"trial {n}: {1e3 * v:.3f} mrad {ps}", flush=True),
        )
    except ValueError as e:
        print(f"error: {e}")
        return 2
    except KeyboardInterrupt:
        print("interrupted: the finished trials are in the storage; run the same command again to resume")
        return 130
    print(
        f"best {1e3 * r['value']:.3f} mrad with {r['params']}; defaults {1e3 * (r['default'] or float('nan')):.3f} mrad; "
        f"{r['trials']} trials"
    )
    return 0


class _CallableModule(types.ModuleType):
    """This module, callable as :func:`tune`: ``slit2fnn.tune(...)`` runs a
    search while ``import slit2fnn.tune`` gives the module."""

    def __call__(self, *args: Any, **kwargs: Any) -> Dict[str, Any]:
        return tune(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule

if __name__ == "__main__":
    raise SystemExit(main())
