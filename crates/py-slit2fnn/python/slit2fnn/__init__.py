"""SLIT2FNN control of a Delta parallel robot (Lu, Zhao, Liu, Neurocomputing 2018).

Thin bindings over the Rust crates ``it2fnn`` (the controller),
``delta-dyn`` (the robot and its runs) and ``delta-run`` (the run path of
the ``delta-cli`` command line): every number is computed by the same Rust
code as the CLI.

- :class:`DeltaRobot`: kinematics and dynamics, numpy in and out, one point
  ``(3,)`` or a batch ``(N, 3)``.
- :class:`Slit2fnn`, :class:`T1fnn`: one joint's controller; :class:`Joints`:
  any number of joints' controllers stepped in one call, numpy in and out.
- :func:`simulate`: a closed-loop run from a run description and/or
  keywords (every run option, ``docs/OPTIONS.md``; their types in
  :mod:`slit2fnn.options`); :func:`run_spec`: the description those
  arguments make; :func:`sim1`, :func:`sim2`, :func:`sim3`: the paper's
  experiments.
- :func:`compare`: controllers (names or your own) on scenarios, a row each.
- :func:`run_sweep`: many runs (a grid, a Monte Carlo, or descriptions you
  give) on threads or a Dask cluster, one row each, resumable; the module
  :mod:`slit2fnn.sweep` (also ``python -m slit2fnn.sweep``, and callable as
  ``slit2fnn.sweep(...)``).
- :mod:`slit2fnn.envs`: a Gymnasium environment of the same robot.
- :mod:`slit2fnn.mujoco`: the controllers on your own robot, any MuJoCo
  model (``track``, ``compare``); :mod:`slit2fnn.tune` (also
  ``slit2fnn.tune(...)`` and ``python -m slit2fnn.tune``): their settings
  searched with Optuna for a robot.

Your own controller (an object with ``step(t, q, qd, q_ref, qd_ref,
qdd_ref) -> tau`` or such a function) and reference (a function ``t -> (x,
xd, xdd)`` or an array of points) run in the same loop as the built-in
ones.

Units are SI throughout: m, rad, s, kg, N·m.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, Dict, Optional

from . import options
from ._native import DeltaRobot, Joints, Slit2fnn, T1fnn, __version__, membership_curves, run_spec, simulate
from .compare import compare

if TYPE_CHECKING:
    from typing_extensions import Unpack

    from . import sweep, tune
    from .options import Controller, PresetOptions
    from .sweep import ROW_FIELDS as SWEEP_FIELDS
    from .sweep import Uniform, sweep_plan, sweep_specs, uniform
    from .sweep import sweep as run_sweep

#: The names that come from :mod:`slit2fnn.sweep`, imported when first
#: used: ``python -m slit2fnn.sweep`` then runs the module once, as the
#: program, rather than also importing it with the package (which Python
#: warns about, in every worker process too).
_FROM_SWEEP = {
    "sweep": None,
    "SWEEP_FIELDS": "ROW_FIELDS",
    "Uniform": "Uniform",
    "sweep_plan": "sweep_plan",
    "sweep_specs": "sweep_specs",
    "uniform": "uniform",
    "run_sweep": "sweep",
}


def __getattr__(name: str) -> Any:
    if name == "tune":
        import importlib

        return importlib.import_module(".tune", __name__)
    if name in _FROM_SWEEP:
        import importlib

        module = importlib.import_module(".sweep", __name__)
        attr = _FROM_SWEEP[name]
        return module if attr is None else getattr(module, attr)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def sim1(controller: Optional[Controller] = None, **options: Unpack[PresetOptions]) -> Dict[str, Any]:
    """Sim 1 of the paper: the circle of Eq. (62), 8 s, from rest (see ``simulate``)."""
    return simulate(preset="sim1", controller=controller, **options)


def sim2(controller: Optional[Controller] = None, **options: Unpack[PresetOptions]) -> Dict[str, Any]:
    """Sim 2: the circle, 16 s; PD alone until 8 s, then the controller (see ``simulate``)."""
    return simulate(preset="sim2", controller=controller, **options)


def sim3(controller: Optional[Controller] = None, **options: Unpack[PresetOptions]) -> Dict[str, Any]:
    """Sim 3: the helix of Eq. (63), 8 s, 2 kg added at 4 s (see ``simulate``)."""
    return simulate(preset="sim3", controller=controller, **options)


__all__ = [
    "DeltaRobot",
    "Joints",
    "SWEEP_FIELDS",
    "Slit2fnn",
    "T1fnn",
    "Uniform",
    "__version__",
    "compare",
    "membership_curves",
    "options",
    "run_spec",
    "run_sweep",
    "sim1",
    "sim2",
    "sim3",
    "simulate",
    "sweep",
    "sweep_plan",
    "sweep_specs",
    "tune",
    "uniform",
]
