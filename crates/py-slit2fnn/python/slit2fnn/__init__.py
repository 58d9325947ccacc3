"""SLIT2FNN control of a Delta parallel robot (Lu, Zhao, Liu, Neurocomputing 2018).

Thin bindings over the Rust crates ``it2fnn`` (the controller),
``delta-dyn`` (the robot and its runs) and ``delta-run`` (the run path of
the ``delta-cli`` command line): every number is computed by the same Rust
code as the CLI.

- :class:`DeltaRobot`: kinematics and dynamics, numpy in and out, one point
  ``(3,)`` or a batch ``(N, 3)``.
- :class:`Slit2fnn`, :class:`T1fnn`: one joint's controller.
- :func:`simulate`: a closed-loop run from a run description and/or
  keywords; :func:`run_spec`: the description those arguments make;
  :func:`sim1`, :func:`sim2`, :func:`sim3`: the paper's experiments.
- :func:`compare`: controllers (names or your own) on scenarios, a row each.
- :func:`sweep`: many runs (a grid, a Monte Carlo, or descriptions you give)
  on threads or a Dask cluster, one row each, resumable (``slit2fnn.sweep``
  is also ``python -m slit2fnn.sweep``).

Your own controller (an object with ``step(t, q, qd, q_ref, qd_ref,
qdd_ref) -> tau`` or such a function) and reference (a function ``t -> (x,
xd, xdd)`` or an array of points) run in the same loop as the built-in
ones; ``slit2fnn.gym`` is a Gymnasium environment of the same robot.

Units are SI throughout: m, rad, s, kg, N·m.
"""

from ._native import DeltaRobot, Slit2fnn, T1fnn, __version__, membership_curves, run_spec, simulate


def sim1(controller=None, **options):
    """Sim 1 of the paper: the circle of Eq. (62), 8 s, from rest (see ``simulate``)."""
    return simulate(preset="sim1", controller=controller, **options)


def sim2(controller=None, **options):
    """Sim 2: the circle, 16 s; PD alone until 8 s, then the controller (see ``simulate``)."""
    return simulate(preset="sim2", controller=controller, **options)


def sim3(controller=None, **options):
    """Sim 3: the helix of Eq. (63), 8 s, 2 kg added at 4 s (see ``simulate``)."""
    return simulate(preset="sim3", controller=controller, **options)


from .compare import compare  # noqa: E402

# The function; the module of the same name runs as `python -m slit2fnn.sweep`.
from .sweep import ROW_FIELDS as SWEEP_FIELDS  # noqa: E402
from .sweep import sweep, sweep_plan, sweep_specs  # noqa: E402

__all__ = ["DeltaRobot", "Slit2fnn", "T1fnn", "simulate", "run_spec", "sim1", "sim2", "sim3", "compare", "membership_curves", "sweep",
           "sweep_plan", "sweep_specs", "SWEEP_FIELDS", "__version__"]
