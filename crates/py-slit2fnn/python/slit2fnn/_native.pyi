"""Type stubs of the native module (units: m, rad, s, kg, N·m)."""

from os import PathLike
from typing import Any, Callable, Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Path = Union[str, PathLike]

__version__: str

class DeltaRobot:
    """A Delta robot; keyword arguments are delta-dyn's DeltaParams TOML keys."""
    def __init__(self, **params: Any) -> None: ...
    @staticmethod
    def from_toml(path: Path) -> "DeltaRobot": ...
    def to_dict(self) -> Dict[str, Any]: ...
    def to_toml(self) -> str: ...
    def inverse_kinematics(self, p: ArrayLike) -> np.ndarray:
        """Joint angles (rad) for tool-centre points (m), (3,) or (N, 3)."""
    def forward_kinematics(self, q: ArrayLike) -> np.ndarray:
        """Tool-centre points (m) for joint angles (rad), (3,) or (N, 3)."""
    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """J (m/rad), (3, 3) or (N, 3, 3)."""
    def mass_matrix(self, q: ArrayLike, payload: float = 0.0) -> np.ndarray:
        """A(q) (kg·m²), (3, 3) or (N, 3, 3)."""
    def gravity_torque(self, q: ArrayLike, payload: float = 0.0) -> np.ndarray:
        """Holding torque (N·m), (3,) or (N, 3)."""
    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, payload: float = 0.0) -> np.ndarray:
        """Torque (N·m) for q (rad), qd (rad/s), qdd (rad/s²)."""
    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, payload: float = 0.0) -> np.ndarray:
        """Acceleration (rad/s²) under tau (N·m)."""
    def to_mjcf(self, payload: float = 0.0) -> str:
        """The robot as a MuJoCo MJCF model (text), ``payload`` kg on the platform."""

class Slit2fnn:
    """One joint's PD + IT2FNN; kwargs: mfs_e, mfs_de (2..5) and it2fnn Config fields."""
    def __init__(self, **config: Any) -> None: ...
    def step(self, e: float, de: float, dt: float, saturated: bool = False) -> Tuple[float, float, float]:
        """(tau, tau_pd, tau_nn) in N·m for e (rad), de (rad/s), dt (s); ``saturated`` freezes learning for the step."""
    def step_feedback(self, e: float, de: float, tau_fb: float, dt: float, saturated: bool = False) -> float:
        """tau_nn (N·m) beside an existing controller commanding ``tau_fb`` (apply tau_fb − tau_nn)."""
    def forward(self, e: float, de: float) -> Dict[str, Any]: ...
    @property
    def state(self) -> Dict[str, Any]: ...
    def load_state(self, state: Dict[str, Any]) -> None: ...
    def freeze(self) -> None: ...
    def unfreeze(self) -> None: ...
    @property
    def frozen(self) -> bool: ...
    def reset(self) -> None: ...
    @property
    def guard_counts(self) -> Dict[str, int]: ...
    def reset_guard_counts(self) -> None: ...
    @property
    def mfs(self) -> Tuple[int, int]: ...

class T1fnn(Slit2fnn):
    """The type-1 counterpart (FOU collapsed)."""

def simulate(
    spec: Optional[Union[Dict[str, Any], Path]] = None,
    *,
    preset: Optional[str] = None,
    name: Optional[str] = None,
    trajectory: Optional[Union[str, Dict[str, Any], Callable[[float], Any], ArrayLike]] = None,
    controller: Optional[Union[str, Dict[str, Any], Slit2fnn, Any]] = None,
    controller_config: Optional[Dict[str, Any]] = None,
    robot: Optional[Union[DeltaRobot, Dict[str, Any]]] = None,
    payload: Optional[float] = None,
    payload_at: Optional[float] = None,
    duration: Optional[float] = None,
    dt: Optional[float] = None,
    substeps: Optional[int] = None,
    switch_at: Optional[float] = None,
    noise: Optional[float] = None,
    seed: Optional[int] = None,
    kp: Optional[float] = None,
    kd: Optional[float] = None,
    beta: Optional[float] = None,
    mcap: Optional[Path] = None,
    log_rate: Optional[float] = None,
    log_compression: Optional[str] = None,
    summary: Optional[Path] = None,
    plots: Optional[Path] = None,
) -> Dict[str, Any]:
    """A closed-loop run (units s, rad, m, kg, N·m): the report's fields, `spec`, and arrays over time.

    `spec` is a run description (dict) or a run file (.toml/.json) or MCAP log to replay;
    keywords left at None keep its value (or the default description's: the helix, no
    payload, SLIT2FNN, 8 s at 1 ms)."""

def run_spec(spec: Optional[Union[Dict[str, Any], Path]] = None, **options: Any) -> Dict[str, Any]:
    """The run description `simulate` would run with the same arguments (no outputs)."""

# The native half of slit2fnn.sweep (see slit2fnn/sweep.py).
def membership_curves(
    network: Union[Slit2fnn, Dict[str, Any]], input: str = "e", x: Optional[ArrayLike] = None, n: int = 201
) -> Dict[str, np.ndarray]:
    """A network's MFs for `input` ("e" or "de"): `x` (n,), `lower` and `upper` (MFs, n)."""
    ...
def sweep_plan(spec: Optional[Union[Dict[str, Any], Path]] = None, **options: Any) -> str: ...
def sweep_len(plan: str) -> int: ...
def sweep_runs(plan: str, ids: List[int], mcap_dir: Optional[Path] = None) -> List[Dict[str, Any]]: ...
def sweep_specs(plan: str, ids: List[int]) -> List[Dict[str, Any]]: ...
def run_rows(items: List[Tuple[int, Union[str, Dict[str, Any]]]], mcap_dir: Optional[Path] = None) -> List[Dict[str, Any]]: ...
def sweep_row_fields() -> List[str]: ...
def sweep_row_format(out: Union[str, Path]) -> str: ...

class Episode:
    """A run advanced one action at a time (the native half of slit2fnn.gym)."""
    def __init__(self, spec: Dict[str, Any], residual: Optional[str] = None) -> None: ...
    def observation(self) -> np.ndarray: ...
    def apply(self, action: List[float]) -> Tuple[bool, Optional[str]]: ...
    def step(self, action: List[float], limit: float, weight: float) -> Tuple[np.ndarray, float, bool, Optional[str]]: ...
    @property
    def done(self) -> bool: ...
    @property
    def t(self) -> float: ...
    @property
    def last_tau(self) -> Tuple[float, float, float]: ...
    @property
    def state(self) -> Tuple[List[float], List[float]]: ...
    def report(self) -> Dict[str, Any]: ...
