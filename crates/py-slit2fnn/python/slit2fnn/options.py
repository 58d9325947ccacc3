"""The run options and the types of slit2fnn's arguments.

:func:`table` is the one table of run options as the native module
declares it (each option's flag, keyword, kind, unit, help and sweep
axis). ``RunOptions`` (the keywords of :func:`slit2fnn.simulate` and
:func:`slit2fnn.run_spec`), ``PresetOptions`` (those of ``sim1`` …
``sim3``) and ``SweepOptions`` (those of :func:`slit2fnn.sweep_plan` and
:func:`slit2fnn.run_sweep`) are generated from it (``docs/OPTIONS.md``);
the test command checks that they are current.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any, Callable, Dict, Literal, Optional, Protocol, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

from ._native import DeltaRobot, Slit2fnn, T1fnn, run_options

if TYPE_CHECKING:
    from typing_extensions import TypeAlias

#: What numpy takes as an array.
ArrayLike = npt.ArrayLike
#: A file or folder.
Path = Union[str, "os.PathLike[str]"]
#: An array of numbers.
FloatArray = npt.NDArray[np.float64]


class ControllerObject(Protocol):
    """A controller of your own: ``step`` returns the three joint torques (N·m)."""

    def step(
        self, t: float, q: FloatArray, qd: FloatArray, q_ref: FloatArray, qd_ref: FloatArray, qdd_ref: FloatArray
    ) -> ArrayLike: ...


#: A controller of your own as a function of ``(t, q, qd, q_ref, qd_ref, qdd_ref)``.
ControllerFunction = Callable[[float, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray], ArrayLike]

#: A controller: a name, its settings, a network, or your own.
Controller = Union["ControllerName", Dict[str, Any], Slit2fnn, T1fnn, ControllerObject, ControllerFunction]

#: A reference of your own: ``t -> (x, xd, xdd)`` of the tool-centre point (m, m/s, m/s²).
TrajectoryFunction = Callable[[float], Tuple[ArrayLike, ArrayLike, ArrayLike]]

#: A sweep axis: a list of values, :func:`slit2fnn.uniform`'s range, or a
#: string ``"0,2,5"`` / ``"LO..HI"``.
AxisValues = Union[str, Sequence[float], Dict[str, Any]]

#: The robot as a keyword: a DeltaRobot, its parameters, or a TOML file.
Robot = Union[DeltaRobot, Dict[str, Any], Path]


def table() -> list[dict[str, Any]]:
    """Every run option as the native module declares it: a dict each of
    ``name``, ``flag``, ``keyword``, ``kind``, ``unit``, ``help``, ``group``,
    ``commands`` and ``axis`` (``None``, or its ``flag``, ``keyword``,
    ``column`` and ``help``)."""
    return run_options()


def axes() -> list[dict[str, Any]]:
    """The sweep axes, in their order (the rows' columns)."""
    return sorted((o["axis"] for o in table() if o["axis"] is not None), key=lambda a: int(a["slot"]))


# <generated from delta_run::options::OPTIONS by `cargo run -p slit2fnn-tools --bin gen`: do not edit>

#: One of the paper's experiments.
PresetName: TypeAlias = Union[Literal["sim1"], Literal["sim2"], Literal["sim3"]]
#: A built-in controller's name.
ControllerName: TypeAlias = Union[
    Literal["slit2fnn"],
    Literal["t1fnn"],
    Literal["pd"],
    Literal["pid"],
    Literal["pd-gravity"],
    Literal["computed-torque"],
    Literal["none"],
]
#: A drive's controller.
DriveName: TypeAlias = Union[Literal["pd"], Literal["pid"], Literal["pd-gravity"], Literal["computed-torque"]]


class RunOptions(TypedDict, total=False):
    """The keywords of `simulate` and `run_spec`: every run option (docs/OPTIONS.md)."""

    #: Start from the paper's sim 1, 2 or 3 (other options override it)
    preset: Optional[PresetName]
    #: The name reports give the run
    name: Optional[str]
    #: circle | helix | pick-place | pick-place:CYCLE_S | waypoints:FILE.csv
    trajectory: Optional[Union[str, Dict[str, Any], TrajectoryFunction, ArrayLike]]
    #: Every controller's settings (TOML, see `delta-cli defaults`)
    controller_config: Optional[Union[Dict[str, Any], Path]]
    #: The controller
    controller: Optional[Controller]
    #: K_P (N·m/rad) of the controller's PD part [N·m/rad]
    kp: Optional[float]
    #: K_D (N·m·s/rad) of the controller's PD part [N·m·s/rad]
    kd: Optional[float]
    #: Learning rate β (N·m/s) of SLIT2FNN and T1FNN [N·m/s]
    beta: Optional[float]
    #: Robot parameters (TOML, see `delta-cli defaults`)
    robot: Optional[Robot]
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
    #: Time constant of the drive's first-order low-pass on the encoder's rate, e.g. 1ms ((0, 1] s; needs --encoder-counts) [s]
    velocity_filter: Optional[float]
    #: Computation delay of the controller's torque, whole control periods (0 to 1000) [control periods]
    delay: Optional[int]
    #: Measurement latency, whole control periods (0 to 1000): the drive and the controller see the sensors' reading this late [control periods]
    measurement_delay: Optional[int]
    #: Command latency, whole control periods (0 to 1000): the drive's and the controller's torque reach the power stage this late [control periods]
    command_delay: Optional[int]
    #: Whether the drive tells the controller when it saturates (learning anti-windup; on by default; the flag turns it off)
    report_saturation: Optional[bool]
    #: An existing drive's controller beside the run's controller, which then learns from the drive's command; `--controller none` runs the drive alone
    drive: Optional[Union[DriveName, Dict[str, Any]]]
    #: Drive periods per control period (1 to 100; 4 = a 4 kHz drive under a 1 kHz controller)
    drive_ticks: Optional[int]
    #: K_P (N·m/rad) of the drive's controller [N·m/rad]
    drive_kp: Optional[float]
    #: K_D (N·m·s/rad) of the drive's controller [N·m·s/rad]
    drive_kd: Optional[float]
    #: K_I (N·m/(rad·s)) of the drive's PID (`--drive pid`) [N·m/(rad·s)]
    drive_ki: Optional[float]
    #: Conditional integration in the drive's PID (`--drive pid`): its integral holds while the torque limit cuts its torque in the direction the error would move it (off by default)
    drive_anti_windup: Optional[bool]
    #: The controller beside the drive learns from the drive's P and D parts alone, a PID drive's integral left out (off by default: from its whole command)
    learn_from_pd: Optional[bool]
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


class PresetOptions(TypedDict, total=False):
    """The keywords of `sim1`, `sim2` and `sim3`: the run options but the preset and the controller."""

    #: The name reports give the run
    name: Optional[str]
    #: circle | helix | pick-place | pick-place:CYCLE_S | waypoints:FILE.csv
    trajectory: Optional[Union[str, Dict[str, Any], TrajectoryFunction, ArrayLike]]
    #: Every controller's settings (TOML, see `delta-cli defaults`)
    controller_config: Optional[Union[Dict[str, Any], Path]]
    #: K_P (N·m/rad) of the controller's PD part [N·m/rad]
    kp: Optional[float]
    #: K_D (N·m·s/rad) of the controller's PD part [N·m·s/rad]
    kd: Optional[float]
    #: Learning rate β (N·m/s) of SLIT2FNN and T1FNN [N·m/s]
    beta: Optional[float]
    #: Robot parameters (TOML, see `delta-cli defaults`)
    robot: Optional[Robot]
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
    #: Time constant of the drive's first-order low-pass on the encoder's rate, e.g. 1ms ((0, 1] s; needs --encoder-counts) [s]
    velocity_filter: Optional[float]
    #: Computation delay of the controller's torque, whole control periods (0 to 1000) [control periods]
    delay: Optional[int]
    #: Measurement latency, whole control periods (0 to 1000): the drive and the controller see the sensors' reading this late [control periods]
    measurement_delay: Optional[int]
    #: Command latency, whole control periods (0 to 1000): the drive's and the controller's torque reach the power stage this late [control periods]
    command_delay: Optional[int]
    #: Whether the drive tells the controller when it saturates (learning anti-windup; on by default; the flag turns it off)
    report_saturation: Optional[bool]
    #: An existing drive's controller beside the run's controller, which then learns from the drive's command; `--controller none` runs the drive alone
    drive: Optional[Union[DriveName, Dict[str, Any]]]
    #: Drive periods per control period (1 to 100; 4 = a 4 kHz drive under a 1 kHz controller)
    drive_ticks: Optional[int]
    #: K_P (N·m/rad) of the drive's controller [N·m/rad]
    drive_kp: Optional[float]
    #: K_D (N·m·s/rad) of the drive's controller [N·m·s/rad]
    drive_kd: Optional[float]
    #: K_I (N·m/(rad·s)) of the drive's PID (`--drive pid`) [N·m/(rad·s)]
    drive_ki: Optional[float]
    #: Conditional integration in the drive's PID (`--drive pid`): its integral holds while the torque limit cuts its torque in the direction the error would move it (off by default)
    drive_anti_windup: Optional[bool]
    #: The controller beside the drive learns from the drive's P and D parts alone, a PID drive's integral left out (off by default: from its whole command)
    learn_from_pd: Optional[bool]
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
    """The keywords of `sweep_plan` and `run_sweep`: the scenario's options, the sweep axes, the controllers and the draws."""

    #: Start from the paper's sim 1, 2 or 3 (other options override it)
    preset: Optional[PresetName]
    #: The name reports give the run
    name: Optional[str]
    #: circle | helix | pick-place | pick-place:CYCLE_S | waypoints:FILE.csv
    trajectory: Optional[Union[str, Dict[str, Any], TrajectoryFunction, ArrayLike]]
    #: Every controller's settings (TOML, see `delta-cli defaults`)
    controller_config: Optional[Union[Dict[str, Any], Path]]
    #: Robot parameters (TOML, see `delta-cli defaults`)
    robot: Optional[Robot]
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
    #: Time constant of the drive's first-order low-pass on the encoder's rate, e.g. 1ms ((0, 1] s; needs --encoder-counts) [s]
    velocity_filter: Optional[float]
    #: Computation delay of the controller's torque, whole control periods (0 to 1000) [control periods]
    delay: Optional[int]
    #: Measurement latency, whole control periods (0 to 1000): the drive and the controller see the sensors' reading this late [control periods]
    measurement_delay: Optional[int]
    #: Command latency, whole control periods (0 to 1000): the drive's and the controller's torque reach the power stage this late [control periods]
    command_delay: Optional[int]
    #: Whether the drive tells the controller when it saturates (learning anti-windup; on by default; the flag turns it off)
    report_saturation: Optional[bool]
    #: An existing drive's controller beside the run's controller, which then learns from the drive's command; `--controller none` runs the drive alone
    drive: Optional[Union[DriveName, Dict[str, Any]]]
    #: Drive periods per control period (1 to 100; 4 = a 4 kHz drive under a 1 kHz controller)
    drive_ticks: Optional[int]
    #: K_P (N·m/rad) of the drive's controller [N·m/rad]
    drive_kp: Optional[float]
    #: K_D (N·m·s/rad) of the drive's controller [N·m·s/rad]
    drive_kd: Optional[float]
    #: K_I (N·m/(rad·s)) of the drive's PID (`--drive pid`) [N·m/(rad·s)]
    drive_ki: Optional[float]
    #: Conditional integration in the drive's PID (`--drive pid`): its integral holds while the torque limit cuts its torque in the direction the error would move it (off by default)
    drive_anti_windup: Optional[bool]
    #: The controller beside the drive learns from the drive's P and D parts alone, a PID drive's integral left out (off by default: from its whole command)
    learn_from_pd: Optional[bool]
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
