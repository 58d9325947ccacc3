"""SLIT2FNN control of a Delta parallel robot (Lu, Zhao, Liu, Neurocomputing 2018).

Thin bindings over the Rust crates ``it2fnn`` (the controller) and
``delta-dyn`` (the robot and its scenarios): every number is computed by the
same Rust code as the ``delta-cli`` command line.

- :class:`DeltaRobot`: kinematics and dynamics, numpy in and out, one point
  ``(3,)`` or a batch ``(N, 3)``.
- :class:`Slit2fnn`, :class:`T1fnn`: one joint's controller.
- :func:`simulate`, :func:`sim1`, :func:`sim2`, :func:`sim3`: closed-loop runs.

Units are SI throughout: m, rad, s, kg, N·m.
"""

from ._native import DeltaRobot, Slit2fnn, T1fnn, __version__, sim1, sim2, sim3, simulate

__all__ = ["DeltaRobot", "Slit2fnn", "T1fnn", "simulate", "sim1", "sim2", "sim3", "__version__"]
