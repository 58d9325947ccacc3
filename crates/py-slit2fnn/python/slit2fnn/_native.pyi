"""Type stubs of the native module (units: m, rad, s, kg, N·m).

The keywords of `simulate`, `run_spec` and `sweep_plan` (`RunOptions`,
`SweepOptions`) are generated from the one table of run options; the test
command checks them against the module (`python -m mypy.stubtest`).
"""

import os
from typing import Any, Callable, Dict, List, Literal, Optional, Protocol, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt
from typing_extensions import Unpack

ArrayLike = npt.ArrayLike
Path = Union[str, "os.PathLike[str]"]
FloatArray = npt.NDArray[np.float64]

#: A built-in controller's name.
ControllerName = Literal["slit2fnn", "t1fnn", "pd", "pid", "pd-gravity", "computed-torque", "none"]

#: A sweep axis' values: a list, `{"values": [...]}` or `{"range": [LO, HI]}`, or a string.
AxisValues = Union[str, Sequence[float], Dict[str, Any]]

class ControllerObject(Protocol):
    """A controller of your own: `step` returns the three joint torques (N·m)."""
    def step(
        self, t: float, q: FloatArray, qd: FloatArray, q_ref: FloatArray, qd_ref: FloatArray, qdd_ref: FloatArray
    ) -> ArrayLike: ...

#: A controller of your own as a function of (t, q, qd, q_ref, qd_ref, qdd_ref).
ControllerFunction = Callable[[float, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray], ArrayLike]

__version__: str

class DeltaRobot:
    """A Delta robot; keyword arguments are delta-dyn's DeltaParams TOML keys."""
    def __init__(self, **params: Any) -> None: ...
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

class T1fnn:
    """The type-1 counterpart of `Slit2fnn` (the FOU collapsed), with the same methods."""
    def __init__(self, **config: Any) -> None: ...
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

# <generated from delta_run::options::OPTIONS by `cargo run -p slit2fnn-tools --bin gen`: do not edit>

class RunOptions(TypedDict, total=False):
    """The keywords of `simulate` and `run_spec`: every run option (docs/OPTIONS.md)."""
    #: Start from the paper's sim 1, 2 or 3 (other options override it)
    preset: Optional[Literal["sim1", "sim2", "sim3"]]
    #: The name reports give the run
    name: Optional[str]
    #: circle | helix | pick-place | pick-place:CYCLE_S | waypoints:FILE.csv
    trajectory: Optional[Union[str, Dict[str, Any], Callable[[float], Tuple[ArrayLike, ArrayLike, ArrayLike]], ArrayLike]]
    #: Every controller's settings (TOML, see `delta-cli defaults`)
    controller_config: Optional[Union[Dict[str, Any], Path]]
    #: The controller
    controller: Optional[Union[ControllerName, Dict[str, Any], Slit2fnn, T1fnn, ControllerObject, ControllerFunction]]
    #: K_P (N·m/rad) of the controller's PD part [N·m/rad]
    kp: Optional[float]
    #: K_D (N·m·s/rad) of the controller's PD part [N·m·s/rad]
    kd: Optional[float]
    #: Learning rate β (N·m/s) of SLIT2FNN and T1FNN [N·m/s]
    beta: Optional[float]
    #: Robot parameters (TOML, see `delta-cli defaults`)
    robot: Optional[Union[DeltaRobot, Dict[str, Any], Path]]
    #: Friction (viscous and Coulomb) of the plant, × nominal [× nominal]
    friction_scale: Optional[float]
    #: Every mass of the plant, × nominal (model-based controllers keep the nominal model) [× nominal]
    mass_scale: Optional[float]
    #: Payload (kg or g), e.g. 2kg, 500g [kg]
    payload: Optional[float]
    #: When the payload arrives (s or ms); 0s = from the start [s]
    payload_at: Optional[float]
    #: Simulated duration (s or ms) [s]
    duration: Optional[float]
    #: Control period (s, ms or us) [s]
    dt: Optional[float]
    #: Plant integration steps (RK4) per control period
    substeps: Optional[int]
    #: Run PD alone until this time, then the controller (sim 2: 8s) [s]
    switch_at: Optional[float]
    #: Sensor noise on q (rad), 10x that on q̇ (rad/s), e.g. 1e-4; 0 = none [rad]
    noise: Optional[float]
    #: Seed of the sensor noise (and of a sweep's draws)
    seed: Optional[int]
    #: The actuator section whole (its fields; the options after it apply on top)
    actuator: Optional[Dict[str, Any]]
    #: Actuator torque saturation per joint (N·m), e.g. 12Nm [N·m]
    torque_limit: Optional[float]
    #: Actuator torque slew-rate limit (N·m/s), e.g. 2000Nm/s [N·m/s]
    slew: Optional[float]
    #: Encoder counts per revolution (2 to 2^30): quantized angles, rates by finite differences [counts/rev]
    encoder_counts: Optional[int]
    #: Computation delay of the controller's torque, whole control periods (0 to 1000) [control periods]
    delay: Optional[int]
    #: Whether the drive tells the controller when it saturates (learning anti-windup; on by default; the flag turns it off)
    report_saturation: Optional[bool]
    #: An existing drive's controller beside the run's controller, which then learns from the drive's command; `--controller none` runs the drive alone
    drive: Optional[Union[Literal["pd", "pid", "pd-gravity", "computed-torque"], Dict[str, Any]]]
    #: Drive periods per control period (1 to 100; 4 = a 4 kHz drive under a 1 kHz controller)
    drive_ticks: Optional[int]
    #: K_P (N·m/rad) of the drive's controller [N·m/rad]
    drive_kp: Optional[float]
    #: K_D (N·m·s/rad) of the drive's controller [N·m·s/rad]
    drive_kd: Optional[float]
    #: K_I (N·m/(rad·s)) of the drive's PID (`--drive pid`) [N·m/(rad·s)]
    drive_ki: Optional[float]
    #: Write an MCAP log (opens in Foxglove; stores the run description)
    mcap: Optional[Path]
    #: Logging rate of the MCAP channels (Hz); the simulation still runs at full rate [Hz]
    log_rate: Optional[float]
    #: Compression of the MCAP log: none (fastest, largest), lz4, zstd (smallest)
    log_compression: Optional[Literal["none", "lz4", "zstd"]]
    #: Write the summary as JSON
    summary: Optional[Path]
    #: Write PNG figures into this folder (created if missing)
    plots: Optional[Path]

class SweepOptions(TypedDict, total=False):
    """The keywords of `sweep_plan` and `sweep`: the scenario's options, the sweep axes, the controllers and the draws."""
    #: Start from the paper's sim 1, 2 or 3 (other options override it)
    preset: Optional[Literal["sim1", "sim2", "sim3"]]
    #: The name reports give the run
    name: Optional[str]
    #: circle | helix | pick-place | pick-place:CYCLE_S | waypoints:FILE.csv
    trajectory: Optional[Union[str, Dict[str, Any], Callable[[float], Tuple[ArrayLike, ArrayLike, ArrayLike]], ArrayLike]]
    #: Every controller's settings (TOML, see `delta-cli defaults`)
    controller_config: Optional[Union[Dict[str, Any], Path]]
    #: Robot parameters (TOML, see `delta-cli defaults`)
    robot: Optional[Union[DeltaRobot, Dict[str, Any], Path]]
    #: Payload (kg or g), e.g. 2kg, 500g [kg]
    payload: Optional[float]
    #: When the payload arrives (s or ms); 0s = from the start [s]
    payload_at: Optional[float]
    #: Simulated duration (s or ms) [s]
    duration: Optional[float]
    #: Control period (s, ms or us) [s]
    dt: Optional[float]
    #: Plant integration steps (RK4) per control period
    substeps: Optional[int]
    #: Run PD alone until this time, then the controller (sim 2: 8s) [s]
    switch_at: Optional[float]
    #: Sensor noise on q (rad), 10x that on q̇ (rad/s), e.g. 1e-4; 0 = none [rad]
    noise: Optional[float]
    #: Seed of the sensor noise (and of a sweep's draws)
    seed: Optional[int]
    #: The actuator section whole (its fields; the options after it apply on top)
    actuator: Optional[Dict[str, Any]]
    #: Actuator torque saturation per joint (N·m), e.g. 12Nm [N·m]
    torque_limit: Optional[float]
    #: Actuator torque slew-rate limit (N·m/s), e.g. 2000Nm/s [N·m/s]
    slew: Optional[float]
    #: Encoder counts per revolution (2 to 2^30): quantized angles, rates by finite differences [counts/rev]
    encoder_counts: Optional[int]
    #: Computation delay of the controller's torque, whole control periods (0 to 1000) [control periods]
    delay: Optional[int]
    #: Whether the drive tells the controller when it saturates (learning anti-windup; on by default; the flag turns it off)
    report_saturation: Optional[bool]
    #: An existing drive's controller beside the run's controller, which then learns from the drive's command; `--controller none` runs the drive alone
    drive: Optional[Union[Literal["pd", "pid", "pd-gravity", "computed-torque"], Dict[str, Any]]]
    #: Drive periods per control period (1 to 100; 4 = a 4 kHz drive under a 1 kHz controller)
    drive_ticks: Optional[int]
    #: K_P (N·m/rad) of the drive's controller [N·m/rad]
    drive_kp: Optional[float]
    #: K_D (N·m·s/rad) of the drive's controller [N·m·s/rad]
    drive_kd: Optional[float]
    #: K_I (N·m/(rad·s)) of the drive's PID (`--drive pid`) [N·m/(rad·s)]
    drive_ki: Optional[float]
    #: sweep axis: Payload values (kg) (a list of values, `uniform(LO, HI)`, or "0,2,5" / "LO..HI")
    payloads: Optional[AxisValues]
    #: sweep axis: Friction scale of the plant (a list of values, `uniform(LO, HI)`, or "0,2,5" / "LO..HI")
    friction_scale: Optional[AxisValues]
    #: sweep axis: Mass scale of the plant (model-based controllers keep the nominal model) (a list of values, `uniform(LO, HI)`, or "0,2,5" / "LO..HI")
    mass_scale: Optional[AxisValues]
    #: sweep axis: Sensor noise standard deviation on q (rad; 10x on q̇; 0 = none) (a list of values, `uniform(LO, HI)`, or "0,2,5" / "LO..HI")
    noise_std: Optional[AxisValues]
    #: sweep axis: Learning rate β of the networks (a list of values, `uniform(LO, HI)`, or "0,2,5" / "LO..HI")
    beta: Optional[AxisValues]
    #: sweep axis: K_P of every controller with a PD part (a list of values, `uniform(LO, HI)`, or "0,2,5" / "LO..HI")
    kp: Optional[AxisValues]
    #: sweep axis: K_D of every controller with a PD part (a list of values, `uniform(LO, HI)`, or "0,2,5" / "LO..HI")
    kd: Optional[AxisValues]
    #: the controllers run at every point (names, or a string "pd,slit2fnn")
    controllers: Optional[Union[str, Sequence[ControllerName]]]
    #: Monte Carlo draws per controller (ranges allowed); none: the grid
    monte_carlo: Optional[int]
# </generated>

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
def run_rows(items: List[Tuple[int, Union[str, Dict[str, Any]]]], mcap_dir: Optional[Path] = None) -> List[Dict[str, Any]]: ...
def sweep_row_fields() -> List[str]: ...
def sweep_row_format(out: Path) -> str: ...

class Episode:
    """A run advanced one action at a time (the native half of slit2fnn.envs)."""
    def __init__(self, spec: Dict[str, Any], residual: Optional[str] = None) -> None: ...
    def observation(self) -> FloatArray: ...
    def apply(self, action: List[float]) -> Tuple[bool, Optional[str]]: ...
    def step(self, action: List[float], limit: float, weight: float) -> Tuple[FloatArray, float, bool, Optional[str]]: ...
    @property
    def done(self) -> bool: ...
    @property
    def t(self) -> float: ...
    @property
    def last_tau(self) -> Tuple[float, float, float]: ...
    @property
    def state(self) -> Tuple[List[float], List[float]]: ...
    def report(self) -> Dict[str, Any]: ...
