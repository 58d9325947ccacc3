"""Type stubs of the native module (units: m, rad, s, kg, N·m).

The keywords of `simulate`, `run_spec` and `sweep_plan` (`RunOptions`,
`SweepOptions`) are generated from the one table of run options into
`slit2fnn.options`; the test command checks this stub against the module
(`python -m mypy.stubtest slit2fnn`).
"""

from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union

from typing_extensions import Self, Unpack, final

from .options import ArrayLike, ControllerName, FloatArray, Path, PresetName, RunOptions, SweepOptions

__all__ = [
    "DeltaRobot",
    "Slit2fnn",
    "Joints",
    "JointLoop",
    "JointsLog",
    "T1fnn",
    "Episode",
    "simulate",
    "run_spec",
    "membership_curves",
    "run_options",
    "option_from_text",
    "sweep_plan",
    "sweep_len",
    "sweep_runs",
    "sweep_specs",
    "run_rows",
    "sweep_row_fields",
    "sweep_row_format",
    "__version__",
    "CONTROLLERS",
    "PRESETS",
]

__version__: str
#: The built-in controllers that control alone, in the order tables list them.
CONTROLLERS: Tuple[ControllerName, ...]
#: The paper's experiments, by name.
PRESETS: Tuple[PresetName, ...]

@final
class DeltaRobot:
    """A Delta robot; keyword arguments are delta-dyn's DeltaParams TOML keys."""
    def __new__(cls, **params: Any) -> Self: ...
    @staticmethod
    def from_toml(path: Path) -> "DeltaRobot": ...
    def to_dict(self) -> Dict[str, Any]: ...
    def to_toml(self) -> str: ...
    def inverse_kinematics(self, p: ArrayLike) -> FloatArray:
        """Joint angles (rad) for tool-centre points (m), (3,) or (N, 3)."""
    def forward_kinematics(self, q: ArrayLike) -> FloatArray:
        """Tool-centre points (m) for joint angles (rad), (3,) or (N, 3)."""
    def jacobian(self, q: ArrayLike) -> FloatArray:
        """J (m/rad), (3, 3) or (N, 3, 3)."""
    def mass_matrix(self, q: ArrayLike, payload: float = 0.0) -> FloatArray:
        """A(q) (kg·m²), (3, 3) or (N, 3, 3)."""
    def gravity_torque(self, q: ArrayLike, payload: float = 0.0) -> FloatArray:
        """Holding torque (N·m), (3,) or (N, 3)."""
    def inverse_dynamics(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike, payload: float = 0.0) -> FloatArray:
        """Torque (N·m) for q (rad), qd (rad/s), qdd (rad/s²)."""
    def forward_dynamics(self, q: ArrayLike, qd: ArrayLike, tau: ArrayLike, payload: float = 0.0) -> FloatArray:
        """Acceleration (rad/s²) under tau (N·m)."""
    def to_mjcf(self, payload: float = 0.0) -> str:
        """The robot as a MuJoCo MJCF model (text), ``payload`` kg on the platform."""

@final
class Slit2fnn:
    """One joint's PD + IT2FNN; kwargs: mfs_e, mfs_de (2..5) and it2fnn Config fields."""
    def __new__(cls, **config: Any) -> Self: ...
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

@final
class T1fnn:
    """The type-1 counterpart of `Slit2fnn` (the FOU collapsed), with the same methods."""
    def __new__(cls, **config: Any) -> Self: ...
    def step(self, e: float, de: float, dt: float, saturated: bool = False) -> Tuple[float, float, float]: ...
    def step_feedback(self, e: float, de: float, tau_fb: float, dt: float, saturated: bool = False) -> float: ...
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

@final
class Joints:
    """n joints' SLIT2FNN (or T1FNN) controllers stepped in one call; kwargs as `Slit2fnn`'s,
    each number also a sequence of one value per joint."""
    def __new__(cls, n: int, controller: str = "slit2fnn", **settings: Any) -> Self:
        """`controller`: "slit2fnn" or "t1fnn"."""
    def __len__(self) -> int: ...
    @property
    def controller(self) -> str: ...
    @property
    def mfs(self) -> Tuple[int, int]: ...
    def step(
        self, e: ArrayLike, de: ArrayLike, dt: float, saturated: Optional[ArrayLike] = None
    ) -> Tuple[FloatArray, FloatArray, FloatArray]:
        """(tau, tau_pd, tau_nn), arrays of n in N·m, for errors e (rad) and rates de (rad/s)."""
    def step_states(
        self,
        q: ArrayLike,
        qd: ArrayLike,
        q_ref: ArrayLike,
        qd_ref: ArrayLike,
        dt: float,
        saturated: Optional[ArrayLike] = None,
    ) -> Tuple[FloatArray, FloatArray, FloatArray]:
        """`step` at e = q_ref − q, de = qd_ref − qd."""
    def step_feedback(
        self, e: ArrayLike, de: ArrayLike, tau_fb: ArrayLike, dt: float, saturated: Optional[ArrayLike] = None
    ) -> FloatArray:
        """tau_nn (n, N·m) beside an existing controller commanding ``tau_fb`` (apply tau_fb − tau_nn)."""
    @property
    def state(self) -> List[Dict[str, Any]]: ...
    def load_state(self, state: List[Dict[str, Any]]) -> None: ...
    def freeze(self) -> None: ...
    def unfreeze(self) -> None: ...
    def reset(self) -> None: ...
    @property
    def guard_counts(self) -> List[Dict[str, int]]: ...

@final
class JointLoop:
    """The control periods of `slit2fnn.mujoco.track` on MuJoCo's own arrays (internal)."""
    def __new__(
        cls,
        controller: Any,
        settings: Dict[str, Any],
        gear: List[float],
        lo: List[float],
        hi: List[float],
        dt: float,
        q_ref: FloatArray,
        qd_ref: FloatArray,
        qpos: FloatArray,
        qvel: FloatArray,
        ctrl: FloatArray,
        qpos_index: List[int],
        dof_index: List[int],
        act_index: List[int],
        names: List[str],
    ) -> Self: ...
    def step(self) -> bool: ...
    @property
    def taken(self) -> int: ...
    def finish(self) -> Dict[str, Any]: ...

@final
class JointsLog:
    """The MCAP log of a `slit2fnn.mujoco.track` run, opened before it and written from its record (internal)."""

    SCENE_RATE_HZ: float
    def __new__(
        cls,
        path: Path,
        joints: List[str],
        metadata: Dict[str, str],
        compression: Optional[str] = None,
        inputs: Sequence[Tuple[str, Path]] = ...,
    ) -> Self: ...
    def write(
        self,
        record: Dict[str, Any],
        gear: List[float],
        scene: Optional[Any] = None,
        events: List[Tuple[float, str, str]] = ...,
    ) -> Dict[str, int]: ...

def simulate(spec: Optional[Union[Dict[str, Any], Path]] = None, **options: Unpack[RunOptions]) -> Dict[str, Any]:
    """A closed-loop run (units s, rad, m, kg, N·m): the report's fields, `spec`, and arrays over time.

    `spec` is a run description (dict) or a run file (.toml/.json) or MCAP log to replay;
    keywords left at None keep its value (or the default description's: the helix, no
    payload, SLIT2FNN, 8 s at 1 ms)."""

def run_spec(spec: Optional[Union[Dict[str, Any], Path]] = None, **options: Unpack[RunOptions]) -> Dict[str, Any]:
    """The run description `simulate` would run with the same arguments (no outputs)."""

def membership_curves(
    network: Union[Slit2fnn, T1fnn, Dict[str, Any]],
    input: Optional[Literal["e", "de"]] = None,
    x: Optional[ArrayLike] = None,
    n: Optional[int] = None,
) -> Dict[str, FloatArray]:
    """A network's MFs for `input` ("e" or "de"): `x` (n,), `lower` and `upper` (MFs, n)."""

def run_options() -> List[Dict[str, Any]]:
    """The run options as the table declares them (name, flag, keyword, kind, unit, help, axis, ...)."""

def option_from_text(name: str, text: str) -> Any:
    """Option `name`'s value from `text` as the command line writes it (units where it has them)."""

# The native half of slit2fnn.sweep (see slit2fnn/sweep.py).
def sweep_plan(spec: Optional[Union[Dict[str, Any], Path]] = None, **options: Unpack[SweepOptions]) -> str: ...
def sweep_len(plan: str) -> int: ...
def sweep_runs(plan: str, ids: List[int], mcap_dir: Optional[Path] = None) -> List[Dict[str, Any]]: ...
def sweep_specs(plan: str, ids: List[int]) -> List[Dict[str, Any]]: ...
def run_rows(
    items: List[Tuple[int, Union[str, Dict[str, Any]]]], mcap_dir: Optional[Path] = None
) -> List[Dict[str, Any]]: ...
def sweep_row_fields() -> List[str]: ...
def sweep_row_format(out: Path) -> str: ...

@final
class Episode:
    """A run advanced one action at a time (the native half of slit2fnn.envs)."""
    def __new__(cls, spec: Dict[str, Any], residual: Optional[str] = None) -> Self: ...
    def observation(self) -> FloatArray: ...
    def apply(self, action: List[float]) -> Tuple[bool, Optional[str]]: ...
    def step(
        self, action: List[float], limit: float, weight: float, penalize_action: bool = False, true_error: bool = False
    ) -> Tuple[FloatArray, float, bool, Optional[str]]: ...
    @property
    def done(self) -> bool: ...
    @property
    def t(self) -> float: ...
    @property
    def last_tau(self) -> Tuple[float, float, float]: ...
    @property
    def state(self) -> Tuple[List[float], List[float]]: ...
    def report(self) -> Dict[str, Any]: ...
