"""Several controllers (names, settings, Python objects) on several
scenarios, one row each: the same numbers as ``delta-cli compare`` for the
built-in controllers."""

from __future__ import annotations

import os
from collections.abc import Iterable
from typing import TYPE_CHECKING, Any, Dict, List, Literal, Union, overload

from . import _check, _native

if TYPE_CHECKING:
    from .options import Controller, Path

#: Scenarios: preset names, run descriptions (dicts) or files, or one of them.
Scenarios = Union[str, Dict[str, Any], "Path", Iterable[Union[str, Dict[str, Any], "Path"]]]
#: Controllers: anything ``simulate(controller=...)`` takes, or several.
Controllers = Union["Controller", Iterable["Controller"]]

#: The report fields a row keeps (no arrays).
ROW_KEYS = (
    "scenario",
    "controller",
    "duration_s",
    "payload_kg",
    "rmse_joint_rad",
    "rmse_position_m",
    "max_abs_error_joint_rad",
    "max_abs_error_position_m",
    "takeover_time_s",
    "guard_counts",
    "wall_time_s",
)


#: The built-in controllers that control alone, in the order tables list them.
ALL = _native.CONTROLLERS

#: The paper's experiments, by name.
PRESETS = _native.PRESETS


@overload
def compare(
    controllers: Controllers = ..., scenarios: Scenarios = ..., *, as_frame: Literal[False] = ..., **keywords: Any
) -> List[Dict[str, Any]]: ...


@overload
def compare(
    controllers: Controllers = ..., scenarios: Scenarios = ..., *, as_frame: Literal[True], **keywords: Any
) -> Any: ...


def compare(
    controllers: Controllers = ALL,
    scenarios: Scenarios = ("sim3",),
    *,
    as_frame: bool = False,
    **keywords: Any,
) -> Any:
    """Runs every controller on every scenario and returns one row (a dict of
    the report's figures) per run, scenario by scenario.

    ``controllers``: names, settings dicts, ``Slit2fnn``/``T1fnn`` objects
    or Python controllers (anything ``simulate(controller=...)`` takes), or
    one of them. ``scenarios``: preset names, run descriptions (dicts) or
    files, or one of them; the keywords (``duration``, ``payload``, ...)
    apply to every scenario.
    ``as_frame=True`` returns a pandas DataFrame (pandas must be
    installed), one column per joint and axis; otherwise a list of dicts.
    """
    listed_controllers, listed_scenarios = _listed(controllers), _listed(scenarios)
    for sc in listed_scenarios:
        if not isinstance(sc, (str, dict, os.PathLike)):
            raise TypeError(
                f"`scenarios` must be preset names, run descriptions (dicts) or files, got {_check.shown(sc)}"
            )
    rows = []
    for sc in listed_scenarios:
        preset = next((p for p in PRESETS if p == sc), None)
        for c in listed_controllers:
            if preset is not None:
                r = _native.simulate(preset=preset, controller=c, **keywords)
            else:
                r = _native.simulate(sc, controller=c, **keywords)
            rows.append({k: r[k] for k in ROW_KEYS})
    if not as_frame:
        return rows
    import pandas as pd

    flat = []
    for r in rows:
        f = {k: v for k, v in r.items() if not isinstance(v, (list, dict))}
        for j in range(3):
            f[f"rmse_joint{j + 1}_rad"] = r["rmse_joint_rad"][j]
            f[f"rmse_{'xyz'[j]}_m"] = r["rmse_position_m"][j]
        flat.append(f)
    return pd.DataFrame(flat)


def _listed(value: Any) -> List[Any]:
    """A list of what was given: one name, settings dict, file or controller
    object is a list of one."""
    if isinstance(value, (str, dict, os.PathLike)) or not isinstance(value, Iterable):
        return [value]
    return list(value)
