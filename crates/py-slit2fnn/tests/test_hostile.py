"""Hostile inputs to the Python module: numpy scalar types are numbers, a
bad value names its keyword, overflowing results are errors, not NaNs,
unknown state keys are refused; and property tests: any call with random
keywords, arrays of odd dtypes, shapes and strides, NaN and inf returns
finite values or raises ValueError / TypeError (never another exception,
never a crash). The property tests are derandomized: the test command sees
the same examples every run (the fuzz targets explore)."""

import json
import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import slit2fnn
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

FINITE_OR_NOT = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, 1e-300, 1e306, -2e306, 1e308, 1e-3, 0.01]),
)


def test_numpy_scalars_are_numbers():
    a = slit2fnn.Slit2fnn(beta=np.float32(2))
    b = slit2fnn.Slit2fnn(beta=2.0)
    assert a.step(0.01, 0.0, 1e-3) == b.step(0.01, 0.0, 1e-3)
    r = slit2fnn.DeltaRobot(arm_mass_kg=np.int64(2))
    assert r.to_dict()["arm_mass_kg"] == 2.0
    res = slit2fnn.simulate(preset="sim1", duration=np.float64(0.1), payload=np.int32(1))
    assert res["payload_kg"] == 1.0


def test_a_bad_keyword_value_names_the_keyword():
    with pytest.raises(ValueError, match="beta"):
        slit2fnn.Slit2fnn(beta=float("nan"))
    with pytest.raises(ValueError, match="arm_mass_kg"):
        slit2fnn.DeltaRobot(arm_mass_kg=float("inf"))


@pytest.mark.parametrize(
    "kw, by",
    [
        (dict(duration=float("nan")), "`duration`"),
        (dict(dt=0.0), "`dt`"),
        (dict(duration=1e6, dt=1e-5), "`duration` and `dt`"),
        (dict(payload=1.0, payload_at=-1.0), "`payload_at`"),
        (dict(trajectory="pick-place:0.0001"), "`trajectory`"),
        (dict(torque_limit=-1.0), "`torque_limit`"),
        (dict(drive="pd", drive_ticks=0), "`drive_ticks`"),
    ],
)
def test_a_run_keyword_out_of_range_is_named_as_typed(kw, by):
    # The checks name the description's field (`duration_s`); the message
    # also names the keyword that set it.
    with pytest.raises(ValueError) as e:
        slit2fnn.simulate(**kw)
    assert str(e.value).endswith(f"(set by {by})"), str(e.value)
    # A value from a description the user gave whole is the description's.
    with pytest.raises(ValueError) as e:
        slit2fnn.simulate({**slit2fnn.run_spec(), "duration_s": -1.0})
    assert "duration_s" in str(e.value) and "set by" not in str(e.value)


@pytest.mark.parametrize(
    "kw, error, message",
    [
        (dict(seed=-1), ValueError, f"`seed` = -1 is not an int in 0..={2**64 - 1}"),
        (dict(seed=2**70), ValueError, f"`seed` = {2**70} is not an int in 0..={2**64 - 1}"),
        (dict(substeps=2**40), ValueError, f"`substeps` = {2**40} is not an int in 0..={2**32 - 1}"),
        (dict(delay=np.int64(-1)), ValueError, f"`delay` = -1 is not an int in 0..={2**32 - 1}"),
        (dict(substeps=1.5), ValueError, f"`substeps` = 1.5 is not an int in 0..={2**32 - 1}"),
        # Too many digits to show: the keyword and the range only.
        (dict(seed=10**100), ValueError, f"`seed` is not an int in 0..={2**64 - 1}"),
        (dict(payload=10**400), ValueError, "`payload` is not a number within ±1.7976931348623157e308"),
        (dict(seed="7"), TypeError, "`seed` must be a number"),
        (dict(log_rate=0), ValueError, "(set by `log_rate`)"),
    ],
)
def test_a_number_a_keyword_cannot_take_is_named_with_its_range(kw, error, message):
    with pytest.raises(error) as e:
        slit2fnn.simulate(duration=0.02, **kw)
    assert str(e.value).endswith(message), str(e.value)


def _state_with(key, value):
    j = slit2fnn.Slit2fnn()
    s = dict(j.state)
    s[key] = value
    j.load_state(s)


def _with_spec_file(tmp_path, text):
    f = tmp_path / "specs.jsonl"
    f.write_text(text)
    return slit2fnn.sweep(os.fspath(f))


SHORT = dict(preset="sim1", duration=0.02, controllers="pd")


@pytest.mark.parametrize(
    "call, error, message",
    [
        # A str keyword given something else.
        (lambda: slit2fnn.simulate(duration=0.02, name=3), TypeError, "`name` must be a str"),
        (lambda: slit2fnn.simulate(preset=3), TypeError, "`preset` must be a str"),
        (
            lambda: slit2fnn.sweep_plan(controllers=[1]),
            TypeError,
            "`controllers` must be a list of names or a string like `pd,slit2fnn`",
        ),
        (lambda: slit2fnn.sweep_specs(3), TypeError, "`plan_json` must be the JSON text of sweep_plan(...), got 3"),
        # A dict's field of the wrong type, named by its path.
        (
            lambda: slit2fnn.simulate(spec={"duration_s": "a"}),
            ValueError,
            '`spec.duration_s`: invalid type: string "a", expected f64',
        ),
        (
            lambda: slit2fnn.simulate(duration=0.02, robot={"shoulder_angles_deg": [0, "a", 240]}),
            ValueError,
            '`robot.shoulder_angles_deg[1]`: invalid type: string "a", expected f64',
        ),
        (
            lambda: slit2fnn.simulate(duration=0.02, controller_config={"pd": {"kp": "a"}}),
            ValueError,
            '`controller_config.pd.kp`: invalid type: string "a", expected f64',
        ),
        (lambda: slit2fnn.Slit2fnn(kp="a"), ValueError, '`kp`: invalid type: string "a", expected f64'),
        (lambda: slit2fnn.DeltaRobot(arm_length_m="a"), ValueError, '`arm_length_m`: invalid type: string "a"'),
        # An unknown field: where it is, and its name once.
        (lambda: slit2fnn.simulate(spec={"nope": 1}), ValueError, "`spec`: unknown field `nope`, expected one of"),
        # An int no number holds (a float overflows at 2**1024).
        (
            lambda: slit2fnn.Slit2fnn(kp=2**1400),
            ValueError,
            "`kp`: an int of 1401 bits is not a number within ±1.7976931348623157e308",
        ),
        # A network's state.
        (lambda: _state_with("q", "x"), TypeError, "`q` must be a number"),
        (lambda: _state_with(3, 0.5), TypeError, "state's keys must be str (allowed are c_e_lower"),
        # The curves' points.
        (lambda: slit2fnn.membership_curves(slit2fnn.Slit2fnn(), n=0), ValueError, "`n` = 0 is outside 2..=1000000"),
        (
            lambda: slit2fnn.membership_curves(slit2fnn.Slit2fnn(), n=10**9),
            ValueError,
            "`n` = 1000000000 is outside 2..=1000000",
        ),
        (
            lambda: slit2fnn.membership_curves(slit2fnn.Slit2fnn(), x=[0.0, math.nan]),
            ValueError,
            "`x` holds NaN, and its values must be finite",
        ),
        (
            lambda: slit2fnn.membership_curves(slit2fnn.Slit2fnn(), x="a"),
            TypeError,
            "`x` must be a list or 1-D array of numbers",
        ),
        (lambda: slit2fnn.membership_curves(slit2fnn.Slit2fnn(), input=3), TypeError, "`input` must be a str"),
        (lambda: slit2fnn.membership_curves(3), ValueError, "`network` must be a Slit2fnn, a T1fnn or one joint's"),
        # A sweep's own keywords.
        (lambda: slit2fnn.sweep(threads="a", **SHORT), TypeError, "`threads` must be an int, got 'a'"),
        (lambda: slit2fnn.sweep(threads=0, **SHORT), ValueError, "`threads` = 0 is outside [1, inf)"),
        (lambda: slit2fnn.sweep(batch_size=1.5, **SHORT), TypeError, "`batch_size` must be an int, got 1.5"),
        (lambda: slit2fnn.sweep(out=3, **SHORT), TypeError, "`out` must be a path (str or os.PathLike), got 3"),
        (lambda: slit2fnn.sweep(3), TypeError, "`specs` must be run descriptions (dicts), an iterable of them"),
        (
            lambda: slit2fnn.compare(["pd"], scenarios=3),
            TypeError,
            "`scenarios` must be preset names, run descriptions (dicts) or files, got 3",
        ),
    ],
)
def test_a_wrong_type_or_field_is_named_as_given(call, error, message):
    with pytest.raises(error) as e:
        call()
    assert message in str(e.value), str(e.value)
    # One line: the input and what it takes.
    assert "\n" not in str(e.value)


def test_a_specs_file_line_that_is_not_json_is_named_by_file_and_line(tmp_path):
    with pytest.raises(ValueError) as e:
        _with_spec_file(tmp_path, '{"run": 0, "spec": {}}\n\n{not json\n')
    assert str(e.value).startswith(f"{tmp_path / 'specs.jsonl'} line 3: not a JSON run description"), str(e.value)


@pytest.mark.parametrize("option", ["--threads", "--batch-size", "--local"])
def test_the_sweep_command_refuses_a_count_below_one(tmp_path, option):
    import subprocess

    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "slit2fnn.sweep",
            "--out",
            str(tmp_path / "r.csv"),
            "--preset",
            "sim1",
            "--duration",
            "0.02",
            option,
            "0",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 2
    assert f"argument {option}: '0' is outside [1, inf)" in r.stderr, r.stderr
    assert not (tmp_path / "r.csv").exists()


def test_the_step_refuses_long_steps_and_keeps_its_state():
    j = slit2fnn.Slit2fnn()
    before = j.state
    for dt in (1e307, 1000.0, 1.0000001, 0.0, -1e-3, float("nan")):
        with pytest.raises(ValueError, match="dt"):
            j.step(0.01, 0.0, dt)
    after = j.state
    assert all(np.array_equal(before[k], after[k]) for k in before)
    try:
        assert all(math.isfinite(x) for x in j.step(2e306, 0.0, 1e-3))
    except ValueError:
        pass
    assert all(math.isfinite(x) for x in j.step(0.01, 0.0, 1e-3))


def test_overflowing_dynamics_is_an_error_not_nan():
    r = slit2fnn.DeltaRobot()
    big = np.full(3, 1e308)
    with pytest.raises(ValueError, match="not finite"):
        r.inverse_dynamics(np.zeros(3), big, big)


def test_load_state_refuses_unknown_keys_and_keeps_its_state():
    j = slit2fnn.Slit2fnn()
    s = j.state
    s["bogus"] = 1
    with pytest.raises(KeyError, match="bogus"):
        j.load_state(s)
    del s["bogus"]
    j.load_state(s)


@settings(max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(FINITE_OR_NOT, FINITE_OR_NOT, FINITE_OR_NOT), min_size=1, max_size=30))
def test_any_step_sequence_is_finite_or_a_value_error(steps):
    j = slit2fnn.Slit2fnn()
    for e, de, dt in steps:
        before = j.state
        try:
            out = j.step(e, de, dt)
        except ValueError:
            after = j.state
            assert all(np.array_equal(before[k], after[k], equal_nan=True) for k in before)
            continue
        assert all(math.isfinite(x) for x in out)


ARRAYS = st.one_of(
    st.lists(FINITE_OR_NOT, min_size=0, max_size=7).map(np.array),
    st.lists(FINITE_OR_NOT, min_size=3, max_size=3).map(lambda v: np.array(v, dtype=np.float32)),
    st.lists(st.integers(-5, 5), min_size=3, max_size=3).map(lambda v: np.array(v, dtype=np.int16)),
    st.lists(FINITE_OR_NOT, min_size=6, max_size=6).map(lambda v: np.array(v)[::2]),
    st.lists(FINITE_OR_NOT, min_size=9, max_size=9).map(lambda v: np.array(v).reshape(3, 3)),
    st.lists(FINITE_OR_NOT, min_size=9, max_size=9).map(lambda v: np.asfortranarray(np.array(v).reshape(3, 3))),
    st.just(np.array(["a", "b", "c"])),
    st.just(np.zeros((2, 2, 2))),
    st.just([0.1, 0.2, 0.3]),
    st.just("not an array"),
)


def _finite(x):
    return bool(np.all(np.isfinite(np.asarray(x, dtype=float))))


@pytest.mark.filterwarnings("ignore:overflow encountered in cast:RuntimeWarning")
@settings(max_examples=300, deadline=None, derandomize=True)
@given(
    st.sampled_from(
        [
            "forward_kinematics",
            "inverse_kinematics",
            "jacobian",
            "mass_matrix",
            "gravity_torque",
            "inverse_dynamics",
            "forward_dynamics",
        ]
    ),
    ARRAYS,
    ARRAYS,
    ARRAYS,
)
def test_robot_calls_are_finite_or_raise_value_or_type_errors(name, a, b, c):
    r = slit2fnn.DeltaRobot()
    f = getattr(r, name)
    nargs = {"inverse_dynamics": 3, "forward_dynamics": 3}.get(name, 1)
    try:
        out = f(*(a, b, c)[:nargs])
    except (ValueError, TypeError):
        return
    assert _finite(out), (name, a, b, c, out)


KEYWORDS = {
    "duration": st.one_of(st.floats(allow_nan=True), st.integers(-5, 5), st.just("1s")),
    "dt": st.one_of(st.floats(), st.just(1e-3), st.just(0)),
    "payload": st.one_of(st.floats(), st.integers(-3, 10)),
    "payload_at": st.floats(),
    "substeps": st.one_of(st.integers(-3, 5000), st.floats()),
    "switch_at": st.floats(),
    "noise": st.floats(),
    "seed": st.one_of(st.integers(-3, 2**70), st.floats()),
    "kp": st.floats(),
    "beta": st.floats(),
    "torque_limit": st.floats(),
    "encoder_counts": st.integers(-3, 2**33),
    "delay": st.integers(-3, 5000),
    "drive": st.sampled_from(["pd", "pid", "slit2fnn", "nope", 3]),
    "controller": st.sampled_from(["pd", "slit2fnn", "none", "t1fnn", "bad", 7, {"kind": "pid", "ki": -1}]),
    "trajectory": st.sampled_from(["circle", "helix", "pick-place:0.5", "pick-place:-1", "nope", 5]),
    "preset": st.sampled_from(["sim1", "sim2", "sim9", 3]),
}


@settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.dictionaries(st.sampled_from(sorted(KEYWORDS)), st.nothing(), max_size=0).flatmap(
        lambda _: st.fixed_dictionaries({}, optional={k: v for k, v in KEYWORDS.items()})
    )
)
def test_simulate_with_random_keywords_is_finite_or_raises(kw):
    # Keep every run short: a valid random run still finishes quickly.
    kw = dict(kw)
    if not isinstance(kw.get("duration"), (int, float)) or not (0 < kw.get("duration", 0.05) <= 0.05):
        kw.setdefault("duration", 0.05)
        if isinstance(kw["duration"], (int, float)) and not (0 < kw["duration"] <= 0.05):
            kw["duration"] = 0.05
    try:
        res = slit2fnn.simulate(**kw)
    except (ValueError, TypeError):
        return
    for key in ("rmse_joint_rad", "q", "tau"):
        assert _finite(res[key]), (kw, key)


CHILD = """
import signal, sys, time
signal.signal(signal.SIGINT, signal.default_int_handler)  # also when started with SIGINT ignored
import slit2fnn
print("ready", flush=True)
try:
    slit2fnn.simulate(duration=20000.0{extra})
    print("finished")
except KeyboardInterrupt:
    print("KeyboardInterrupt")
except BaseException as e:
    print("other", type(e).__name__, e)
"""


@pytest.mark.parametrize("delay", [0.0, 0.05, 0.3, 1.5])
@pytest.mark.parametrize("extra", ["", ", controller='pd'", ", mcap=LOG"])
def test_ctrl_c_in_the_first_simulate_of_a_process_is_a_keyboard_interrupt(tmp_path, delay, extra):
    # The first simulate of a process, interrupted at any point (validation
    # of the 2e7-step run's workspace walk, NumPy's first use, the run):
    # KeyboardInterrupt, never a PanicException, and no temporary file.
    import signal
    import subprocess
    import time

    code = CHILD.format(extra=extra.replace("LOG", repr(str(tmp_path / "run.mcap"))))
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(delay)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert out.strip() == "KeyboardInterrupt", (out, err)
    assert "PanicException" not in err and "panicked" not in err, err
    assert not [f for f in os.listdir(tmp_path) if f.startswith(".")], os.listdir(tmp_path)


FULL_CHILD = """
import os, resource, signal, sys
# The file-size limit refuses a write part-way through the log (EFBIG),
# on the log's writer thread, as a full disk would.
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, (2_000_000, resource.getrlimit(resource.RLIMIT_FSIZE)[1]))
import slit2fnn
try:
    slit2fnn.simulate(duration=120.0, mcap=sys.argv[1])
    print("finished")
except ValueError as e:
    print("ValueError", e)
"""


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_FSIZE and SIGXFSZ as on Linux")
def test_a_log_write_failing_mid_run_is_one_error_with_the_systems_reason_and_leaves_nothing(tmp_path):
    import subprocess

    log = tmp_path / "run.mcap"
    p = subprocess.run([sys.executable, "-c", FULL_CHILD, str(log)], capture_output=True, text=True, timeout=120)
    out = p.stdout.strip()
    # The log named as the user gave it, then what failed and why.
    assert out.startswith(f"ValueError {log}: writing the MCAP log: File too large"), (out, p.stderr)
    assert "panicked" not in p.stderr, p.stderr
    assert os.listdir(tmp_path) == []


# Round three, class 3: an output on a file the run reads, or inside the
# plots folder under a figure's name, is refused before the run.
def test_an_output_that_lands_on_an_input_is_refused_before_the_run(tmp_path):
    slit2fnn.simulate(preset="sim1", duration=0.2, summary=tmp_path / "s.json", mcap=tmp_path / "log.mcap")
    points = tmp_path / "w.csv"
    points.write_text("t,x,y,z\n0,0,0,-0.85\n1,0.01,0,-0.85\n")
    cases = [
        (dict(spec=tmp_path / "log.mcap", mcap=tmp_path / "log.mcap"), tmp_path / "log.mcap", "(--spec, spec=)"),
        (
            dict(trajectory=f"waypoints:{points}", duration=0.5, summary=tmp_path / "." / "w.csv"),
            points,
            "(--trajectory, trajectory=)",
        ),
    ]
    for kw, file, by in cases:
        before = file.read_bytes()
        with pytest.raises(ValueError, match=re.escape(f"is read by this run {by}")):
            slit2fnn.simulate(**kw)
        assert file.read_bytes() == before
    with pytest.raises(ValueError, match="a figure of the plots folder"):
        slit2fnn.simulate(preset="sim1", duration=0.2, plots=tmp_path / "figs", summary=tmp_path / "figs" / "q.png")


# Round three, class 4: a controller that changes the arrays it is handed
# sees each step's values all the same, and never a Rust panic.
def _pd_on(q, qd, q_ref, qd_ref):
    return [100.0 * (q_ref[j] - q[j]) + 10.0 * (qd_ref[j] - qd[j]) for j in range(3)]


@pytest.mark.parametrize(
    "change",
    [
        lambda q: q.setflags(write=False),
        lambda q: q.resize(7, refcheck=False),
        lambda q: setattr(q, "shape", (3, 1)),
        lambda q: setattr(q, "dtype", np.int64),
    ],
    ids=["read-only", "resized", "reshaped", "retyped"],
)
def test_a_controller_that_changes_its_arrays_sees_every_steps_values(change):
    def plain(t, q, qd, q_ref, qd_ref, qdd_ref):
        return _pd_on(q, qd, q_ref, qd_ref)

    seen = []

    def changing(t, q, qd, q_ref, qd_ref, qdd_ref):
        values = (q.copy(), qd.copy(), q_ref.copy(), qd_ref.copy())
        seen.append(values[0][0])
        change(q)
        return _pd_on(*values)

    want = slit2fnn.simulate(preset="sim1", duration=0.3, controller=plain)
    got = slit2fnn.simulate(preset="sim1", duration=0.3, controller=changing)
    assert got["rmse_joint_rad"] == want["rmse_joint_rad"]
    assert np.array_equal(got["q"], want["q"])
    assert len(set(seen)) > 100, "the values change from step to step"


# Round three, class 6: a run whose arrays memory cannot hold is refused
# before it starts, with the estimate (not an abort of the interpreter).
def test_a_run_too_long_for_memory_is_refused_with_the_estimate():
    # Under a 3 GB address-space limit, a run whose arrays take 7 GB (2e7
    # steps of 352 bytes): refused before it starts, the interpreter alive.
    code = """
import resource, time, slit2fnn
resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
t0 = time.monotonic()
try:
    slit2fnn.simulate(preset="sim1", duration=2e4, dt=1e-3)
except MemoryError as e:
    print("refused:", e)
print("alive after", round(time.monotonic() - t0), "s")
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert re.search(r"refused: keeping the arrays of 20000000 control steps would take about 7\.0 GB", r.stdout), (
        r.stdout
    )
    assert "alive after" in r.stdout


# Round three, class 12: a huge number is shown short in a message, and a
# run file named by `spec=` whose value is out of range is named.
def test_errors_show_numbers_short_and_name_the_file(tmp_path):
    c = slit2fnn.Slit2fnn()
    with pytest.raises(ValueError) as e:
        c.step(0.1, 0.0, 10**300)
    assert "`dt` = 1e300 is outside" in str(e.value) and len(str(e.value)) < 120, e.value
    spec = tmp_path / "run.json"
    good = slit2fnn.run_spec(preset="sim1")
    spec.write_text(json.dumps(dict(good, dt_s=5.0)))
    with pytest.raises(ValueError, match=re.escape(f"(in the description read from {spec})")):
        slit2fnn.simulate(spec=spec)


# Round three, class 2: whatever a rows file or its record holds (a crashed
# writer's, another program's, a hostile user's), resuming a sweep over it
# returns the plan's rows or refuses with a ValueError naming the file, and
# a refused file is left as it was. Derandomized, as the others.
_SWEEP = dict(preset="sim1", duration=0.05, controllers="pd", payloads=[0, 1], seed=3)
_ROWS = {}


def _good_rows(tmp: str) -> bytes:
    if "csv" not in _ROWS:
        out = os.path.join(tmp, "good.csv")
        slit2fnn.sweep(out=out, **_SWEEP)
        with open(out, "rb") as f:
            _ROWS["csv"] = f.read()
        with open(out + ".sweep.json", "rb") as f:
            _ROWS["record"] = f.read()
    return _ROWS["csv"]


@settings(
    max_examples=300, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    cut=st.integers(min_value=0, max_value=400),
    junk=st.binary(max_size=60),
    line=st.text(max_size=80),
    record=st.one_of(st.none(), st.binary(max_size=80)),
)
def test_any_rows_file_resumes_to_the_plan_or_is_refused_naming_it(tmp_path, cut, junk, line, record):
    good = _good_rows(str(tmp_path))
    out = tmp_path / f"rows-{abs(hash((cut, junk, line, record)))}.csv"
    data = good[:cut] + junk + line.encode("utf-8", "surrogatepass") + good[cut:]
    out.write_bytes(data)
    Path(str(out) + ".sweep.json").write_bytes(_ROWS["record"] if record is None else record)
    want = slit2fnn.sweep(**_SWEEP)
    try:
        rows = slit2fnn.sweep(out=out, **_SWEEP)
    except ValueError as e:
        assert str(e).startswith(str(out)), e
        assert out.read_bytes() == data, "a refused file is left as it was"
    except UnicodeDecodeError:
        pytest.fail("a rows file that is not UTF-8 must be a ValueError naming it")
    else:
        assert rows == want
