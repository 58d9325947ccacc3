"""Tests of the slit2fnn Python module (run by ./scripts/test in its venv)."""

import json
import math
import os
import subprocess
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest
import slit2fnn

HOME = np.array([0.0, 0.0, -0.6769])
ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="module")
def robot():
    return slit2fnn.DeltaRobot()


def points():
    return np.array([[0.0, 0.0, -0.6769], [0.05, -0.03, -0.7], [-0.1, 0.08, -0.65]])


# ---- DeltaRobot -------------------------------------------------------------


def test_home_is_the_paper_configuration(robot):
    q = robot.inverse_kinematics(HOME)
    assert q.shape == (3,) and q.dtype == np.float64
    assert np.allclose(np.degrees(q), 23.68, atol=0.005)
    assert np.allclose(robot.forward_kinematics(q), HOME, atol=1e-12)


def test_batches_equal_single_calls(robot):
    p = points()
    q = robot.inverse_kinematics(p)
    assert q.shape == (3, 3)
    for i in range(3):
        assert np.array_equal(q[i], robot.inverse_kinematics(p[i]))
    assert np.allclose(robot.forward_kinematics(q), p, atol=1e-12)
    j = robot.jacobian(q)
    assert j.shape == (3, 3, 3)
    assert np.array_equal(j[1], robot.jacobian(q[1]))
    a = robot.mass_matrix(q, payload=2.0)
    assert a.shape == (3, 3, 3) and np.allclose(a, np.transpose(a, (0, 2, 1)))
    g = robot.gravity_torque(q)
    assert g.shape == (3, 3) and np.array_equal(g[2], robot.gravity_torque(q[2]))


def test_jacobian_matches_finite_differences(robot):
    q = robot.inverse_kinematics(points()[1])
    h = 1e-6
    fd = np.column_stack(
        [(robot.forward_kinematics(q + h * e) - robot.forward_kinematics(q - h * e)) / (2 * h) for e in np.eye(3)]
    )
    assert np.allclose(robot.jacobian(q), fd, atol=1e-7)


def test_inverse_dynamics_undoes_forward_dynamics(robot):
    q = robot.inverse_kinematics(points())
    qd = np.array([[0.3, -0.2, 0.1]] * 3)
    tau = np.array([[-2.0, -3.0, -1.5]] * 3)
    qdd = robot.forward_dynamics(q, qd, tau, payload=1.5)
    assert np.allclose(robot.inverse_dynamics(q, qd, qdd, payload=1.5), tau, atol=1e-9)
    # At rest under the gravity torque nothing accelerates.
    assert np.allclose(robot.forward_dynamics(q[0], [0, 0, 0], robot.gravity_torque(q[0])), 0.0, atol=1e-9)


def test_dtypes_convert_and_shapes_are_checked(robot):
    assert np.array_equal(robot.inverse_kinematics([0, 0, -0.6769]), robot.inverse_kinematics(HOME))
    as32 = robot.inverse_kinematics(HOME.astype(np.float32))
    assert as32.dtype == np.float64 and np.allclose(as32, robot.inverse_kinematics(HOME), atol=1e-6)
    with pytest.raises(TypeError, match=r"\(3,\) or \(N, 3\)"):
        robot.inverse_kinematics([1.0, 2.0])
    with pytest.raises(TypeError):
        robot.jacobian(np.zeros((2, 2)))
    with pytest.raises(TypeError):
        robot.inverse_kinematics("home")
    with pytest.raises(TypeError, match="same shape"):
        robot.inverse_dynamics(np.zeros((2, 3)), np.zeros(3), np.zeros(3))


def test_bad_values_raise_value_error(robot):
    with pytest.raises(ValueError, match="unreachable"):
        robot.inverse_kinematics([0.0, 0.0, -1.5])
    with pytest.raises(ValueError, match="payload"):
        robot.gravity_torque(robot.inverse_kinematics(HOME), payload=-1.0)
    with pytest.raises(ValueError, match="arm_lenght_m"):
        slit2fnn.DeltaRobot(arm_lenght_m=0.3)
    with pytest.raises(ValueError, match="platform_mass_kg"):
        slit2fnn.DeltaRobot(platform_mass_kg=-1.0)


def test_parameters_round_trip(tmp_path):
    r = slit2fnn.DeltaRobot(arm_mass_kg=1.2, shoulder_angles_deg=[90.0, 210.0, 330.0])
    d = r.to_dict()
    assert d["arm_mass_kg"] == 1.2 and d["shoulder_angles_deg"] == [90.0, 210.0, 330.0]
    assert slit2fnn.DeltaRobot(**d).to_dict() == d
    f = tmp_path / "robot.toml"
    f.write_text(r.to_toml())
    assert slit2fnn.DeltaRobot.from_toml(f).to_dict() == d
    with pytest.raises(ValueError, match="no/such"):
        slit2fnn.DeltaRobot.from_toml("/no/such/robot.toml")


# ---- Slit2fnn ----------------------------------------------------------------


def test_step_returns_the_three_torques():
    c = slit2fnn.Slit2fnn()
    tau, tau_pd, tau_nn = c.step(0.01, -0.1, 1e-3)
    assert tau_pd == 80 * 0.01 + 5 * -0.1
    assert tau == tau_pd - tau_nn
    assert c.mfs == (2, 2) and slit2fnn.Slit2fnn(mfs_e=5, mfs_de=3).mfs == (5, 3)


def test_saturated_steps_freeze_learning_like_step_feedback_beside_its_own_pd():
    a, b = slit2fnn.Slit2fnn(mfs_e=3), slit2fnn.Slit2fnn(mfs_e=3)
    for k in range(600):
        t = k * 1e-3
        e, de = 0.03 * math.sin(2.0 * t), 0.06 * math.cos(2.0 * t)
        saturated = (k // 40) % 3 == 1
        tau, tau_pd, tau_nn = a.step(e, de, 1e-3, saturated=saturated)
        assert tau_pd == 80.0 * e + 5.0 * de and tau == tau_pd - tau_nn
        assert b.step_feedback(e, de, tau_pd, 1e-3, saturated=saturated) == tau_nn
    frozen = sum((k // 40) % 3 == 1 for k in range(600))
    assert a.guard_counts["saturation_frozen"] == frozen == b.guard_counts["saturation_frozen"]
    assert a.state["f"].tolist() == b.state["f"].tolist()
    # A saturated step learns nothing: the consequents stay as they were.
    f = a.state["f"].copy()
    a.step(0.05, 0.0, 1e-3, saturated=True)
    assert (a.state["f"] == f).all()


def test_forward_returns_every_layer():
    c = slit2fnn.Slit2fnn(mfs_e=3, mfs_de=2)
    for _ in range(50):
        c.step(0.02, 0.1, 1e-3)
    layers = c.forward(0.01, 0.05)
    assert layers["mu_e_lower"].shape == (3,) and layers["mu_de_upper"].shape == (2,)
    assert layers["w_lower_norm"].shape == (3, 2)
    assert math.isclose(layers["w_lower_norm"].sum(), 1.0) and math.isclose(layers["w_upper_norm"].sum(), 1.0)
    assert np.all(layers["mu_e_lower"] <= layers["mu_e_upper"] + 1e-15)
    q = c.state["q"]
    assert math.isclose(layers["tau_nn"], q * layers["y_l"] + (1 - q) * layers["y_r"], rel_tol=1e-12)


def test_state_round_trip_and_rejected_state():
    a = slit2fnn.Slit2fnn()
    for k in range(300):
        a.step(0.02 * math.sin(k * 0.01), 0.02 * math.cos(k * 0.01), 1e-3)
    s = a.state
    b = slit2fnn.Slit2fnn()
    b.load_state(s)
    for key, v in b.state.items():
        assert np.array_equal(v, s[key]), key
    a.load_state(s)  # both now start without a derivative history
    for _ in range(100):
        assert a.step(0.01, 0.02, 1e-3) == b.step(0.01, 0.02, 1e-3)
    before = b.state
    bad = dict(before, q=2.0)
    with pytest.raises(ValueError, match="q"):
        b.load_state(bad)
    with pytest.raises(TypeError, match="shape"):
        b.load_state(dict(before, f=np.zeros((3, 3))))
    with pytest.raises(KeyError):
        b.load_state({"q": 0.5})
    for key, v in b.state.items():
        assert np.array_equal(v, before[key]), f"{key} changed after a rejected load"


def test_freeze_reset_guards_and_errors():
    c = slit2fnn.Slit2fnn()
    c.step(0.02, 0.0, 1e-3)
    assert c.guard_counts["q_regularized"] == 1
    c.freeze()
    s = c.state
    c.step(0.02, 0.0, 1e-3)
    assert c.frozen and all(np.array_equal(v, s[k]) for k, v in c.state.items())
    c.unfreeze()
    c.reset()
    assert c.guard_counts["q_regularized"] == 0
    with pytest.raises(ValueError, match="dt"):
        c.step(0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="e"):
        c.step(float("nan"), 0.0, 1e-3)
    with pytest.raises(ValueError, match="beta"):
        slit2fnn.Slit2fnn(beta=0.0)
    with pytest.raises(ValueError, match="mfs_e"):
        slit2fnn.Slit2fnn(mfs_e=7)
    with pytest.raises(ValueError):
        slit2fnn.Slit2fnn(betta=2.0)
    assert slit2fnn.Slit2fnn(guards={"q_epsilon": 0.2}).step(0.0, 0.0, 1e-3) == (0.0, 0.0, 0.0)


def pendulum(ctl, seconds=10.0, dt=1e-3):
    """A gravity-loaded arm tracking 0.5 + 0.3 sin(pi t); returns (rmse over the last 4 s, rms tau_pd, rms tau_nn)."""
    m, length, g, b = 1.0, 0.3, 9.81, 0.1
    th, om = 0.5, 0.0
    errs, pds, nns = [], [], []
    n = int(seconds / dt)
    for k in range(n):
        t = k * dt
        e = 0.5 + 0.3 * math.sin(math.pi * t) - th
        de = 0.3 * math.pi * math.cos(math.pi * t) - om
        tau, tau_pd, tau_nn = ctl.step(e, de, dt)
        om += dt * (tau - m * g * length * math.sin(th) - b * om) / (m * length * length)
        th += dt * om
        if k >= n - int(4.0 / dt):
            errs.append(e)
            pds.append(tau_pd)
            nns.append(tau_nn)

    def rms(v):
        return math.sqrt(sum(x * x for x in v) / len(v))

    return rms(errs), rms(pds), rms(nns)


def test_the_network_takes_over_a_gravity_load():
    pd = slit2fnn.Slit2fnn()
    pd.freeze()  # f = 0: PD alone
    e_pd, _, _ = pendulum(pd)
    e, rms_pd, rms_nn = pendulum(slit2fnn.Slit2fnn())
    assert e < 0.4 * e_pd
    assert rms_pd < 0.2 * rms_nn
    e1, _, _ = pendulum(slit2fnn.T1fnn())
    assert e1 < 0.4 * e_pd


# ---- simulate ----------------------------------------------------------------


def cli():
    exe = os.environ.get("DELTA_CLI") or str(ROOT / "target" / "debug" / "delta-cli")
    if not Path(exe).exists():
        pytest.fail(f"the delta-cli binary is needed at {exe} (cargo build -p delta-cli, or set DELTA_CLI)")
    return exe


def stable(report):
    """The report's fields that do not depend on the machine."""
    return {k: v for k, v in report.items() if k not in ("wall_time_s", "real_time_factor")}


@pytest.mark.parametrize("preset", ["sim1", "sim2", "sim3"])
def test_every_preset_equals_the_cli_summary(tmp_path, preset):
    res = slit2fnn.simulate(preset=preset)
    out = tmp_path / "summary.json"
    subprocess.run([cli(), "run", "--preset", preset, "--summary", str(out)], check=True, capture_output=True)
    summary = json.loads(out.read_text())
    assert summary.keys() - {"wall_time_s", "real_time_factor"} <= res.keys()
    assert stable({k: res[k] for k in summary}) == stable(summary)
    assert res["scenario"] == preset
    n = len(res["t"])
    assert n == int(round(res["duration_s"] / 1e-3)) and res["q"].shape == (n, 3) and res["tau_nn"].shape == (n, 3)
    rmse = np.sqrt(np.mean((res["q_ref"] - res["q"]) ** 2, axis=0))
    assert np.allclose(rmse, res["rmse_joint_rad"], rtol=1e-12)
    assert np.all(np.abs(res["tau"] - (res["tau_pd"] - res["tau_nn"])) < 1e-12)


def test_sim_functions_are_the_presets():
    a, b = slit2fnn.sim1(controller="pd"), slit2fnn.simulate(preset="sim1", controller="pd")
    assert stable({k: v for k, v in a.items() if not isinstance(v, np.ndarray)}) == stable(
        {k: v for k, v in b.items() if not isinstance(v, np.ndarray)}
    )


def test_a_run_replays_from_its_spec_and_from_its_log(tmp_path):
    log = tmp_path / "run.mcap"
    a = slit2fnn.simulate(preset="sim3", controller="t1fnn", duration=2.0, noise=1e-4, seed=4, beta=3.0, mcap=log)
    assert a["spec"]["controller"]["kind"] == "t1fnn" and a["spec"]["seed"] == 4
    for spec in (a["spec"], log, str(log)):
        b = slit2fnn.simulate(spec)
        assert b["rmse_joint_rad"] == a["rmse_joint_rad"] and b["guard_counts"] == a["guard_counts"]
        assert np.array_equal(a["q"], b["q"]) and np.array_equal(a["tau"], b["tau"])
    # Keywords on top of a description override it.
    c = slit2fnn.simulate(a["spec"], duration=1.0)
    assert c["duration_s"] == 1.0 and len(c["t"]) == 1000
    toml = tmp_path / "run.toml"
    subprocess.run([cli(), "run", "--spec-from", str(log), "--print-spec"], check=True, stdout=toml.open("w"))
    assert slit2fnn.simulate(toml)["rmse_joint_rad"] == a["rmse_joint_rad"]


def test_run_spec_fills_the_description_without_running():
    s = slit2fnn.run_spec(preset="sim3", payload=5.0)
    assert s["events"] == [{"kind": "payload", "at_s": 4.0, "kg": 5.0}] and s["name"] is None
    d = slit2fnn.run_spec()
    assert d["trajectory"] == {"kind": "helix"} and d["payload_kg"] == 0.0 and d["controller"]["kind"] == "slit2fnn"
    assert slit2fnn.run_spec(trajectory="pick-place:1.5")["trajectory"]["cycle_s"] == 1.5
    assert slit2fnn.run_spec(trajectory={"kind": "circle"})["trajectory"] == {"kind": "circle"}
    # numpy scalars are numbers.
    t = slit2fnn.run_spec(controller="pd", kp=np.float32(90), duration=np.int64(2))
    assert t["controller"]["kp"] == 90.0 and t["duration_s"] == 2.0
    with pytest.raises(TypeError, match="unexpected keyword argument `payloadd`"):
        slit2fnn.run_spec(payloadd=1.0)
    with pytest.raises(ValueError, match="beta"):
        slit2fnn.run_spec(controller="pd", beta=3.0)
    with pytest.raises(ValueError, match="sim4"):
        slit2fnn.run_spec(preset="sim4")
    with pytest.raises(TypeError, match="not both"):
        slit2fnn.run_spec(d, preset="sim1")


def test_plots_and_summary_from_python(tmp_path):
    r = slit2fnn.simulate(preset="sim1", duration=1.0, plots=tmp_path / "figs", summary=tmp_path / "s.json")
    assert sorted(p.name for p in (tmp_path / "figs").iterdir()) == sorted(
        [
            "joint_errors.png",
            "position_errors.png",
            "tau_pd.png",
            "tau_nn.png",
            "q.png",
            "trajectory_xy.png",
            "membership_functions.png",
        ]
    )
    assert stable(json.loads((tmp_path / "s.json").read_text())) == stable(
        {k: v for k, v in r.items() if k in json.loads((tmp_path / "s.json").read_text())}
    )


def test_ctrl_c_interrupts_a_long_run_and_keeps_a_valid_log(tmp_path):
    import signal

    from mcap.reader import make_reader

    log = tmp_path / "long.mcap"
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    t0 = __import__("time").monotonic()
    with pytest.raises(KeyboardInterrupt):
        slit2fnn.simulate(duration=600.0, mcap=log)
    assert __import__("time").monotonic() - t0 < 30
    with open(log, "rb") as f:
        n = sum(1 for _ in make_reader(f).iter_messages(topics=["/joint_state"]))
    assert 0 < n < 600_000


def test_presets_and_learning_state():
    s2 = slit2fnn.sim2(controller="slit2fnn")
    assert s2["controller"] == "pd+slit2fnn" and s2["duration_s"] == 16.0
    lq = s2["learning_q"]
    t = s2["t"]
    assert np.all(np.isnan(lq[t < 8.0 - 1e-9])) and np.all(np.isfinite(lq[t >= 8.0]))
    s3 = slit2fnn.sim3(controller="pd")
    t = s3["t"]
    assert s3["payload_kg"] == 2.0 and s3["takeover_time_s"] is None and s3["guard_counts"] is None
    assert np.all(s3["payload"][t[:8000] >= 4.0] == 2.0)


def test_result_arrays_are_contiguous_independent_and_consistent():
    # The arrays are views of one block per run: each must still be a
    # C-contiguous (N,) or (N, 3) array of its own values, and two runs'
    # arrays must not share memory.
    a = slit2fnn.simulate(preset="sim1", controller="pd", duration=0.05)
    b = slit2fnn.simulate(preset="sim1", controller="pd", duration=0.05)
    n = len(a["t"])
    assert n == 50 and np.allclose(np.diff(a["t"]), 1e-3)
    for key in ("t", "payload", "q", "q_ref", "qd", "x", "tau", "tau_pd", "tau_nn", "learning_q"):
        arr = a[key]
        assert arr.flags["C_CONTIGUOUS"] and arr.flags["WRITEABLE"], key
        assert arr.shape == ((n,) if key in ("t", "payload") else (n, 3)), key
        assert not np.shares_memory(arr, b[key]), key
    # tau is the sum of its two parts; the tracking error starts at zero.
    assert np.allclose(a["tau"], a["tau_pd"] + a["tau_nn"])
    assert np.allclose(a["q"][0], a["q_ref"][0])
    before = b["q"].copy()
    a["q"][:] = 0.0
    assert np.array_equal(b["q"], before) and np.all(a["tau"] == b["tau"])


def test_threads_run_concurrently_with_identical_results():
    args = [dict(trajectory="circle", controller=c, duration=2.0) for c in ["pd", "slit2fnn", "t1fnn", "pid"]]
    seq = [slit2fnn.simulate(**a) for a in args]
    with ThreadPoolExecutor(max_workers=4) as ex:
        par = list(ex.map(lambda a: slit2fnn.simulate(**a), args))
    for a, b in zip(seq, par):
        assert a["rmse_joint_rad"] == b["rmse_joint_rad"]
        assert np.array_equal(a["q"], b["q"])
    # The GIL is released during a run: another Python thread runs meanwhile.
    # Shown by what that thread does rather than by how often it is scheduled
    # (a ticker counting 1 ms waits saw 2 ticks in a 7 ms run under a loaded
    # CI): it interrupts the run, which it could only do after a run holding
    # the GIL had returned. The run is 200 s of simulated time (about 0.4 s
    # here), a hundredfold margin over waking a thread.
    import _thread

    started = threading.Event()

    def interrupter():
        started.wait()
        _thread.interrupt_main()

    th = threading.Thread(target=interrupter)
    th.start()
    result, interrupted = None, False
    try:
        started.set()
        result = slit2fnn.simulate(duration=200.0, controller="slit2fnn")
        th.join()  # where the interrupt lands after a run that held the GIL
    except KeyboardInterrupt:
        interrupted = True
    th.join()
    assert interrupted and result is None


@pytest.mark.parametrize("compression", [None, "none", "lz4", "zstd"])
def test_mcap_from_python_reads_back(tmp_path, compression):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    path = tmp_path / "run.mcap"
    options = {} if compression is None else {"log_compression": compression}
    res = slit2fnn.simulate(trajectory="helix", duration=1.0, mcap=str(path), **options)
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        schemas = {s.name: s.encoding for s in summary.schemas.values()}
        assert schemas["slit2fnn/msg/JointState"] == "ros2msg"
        assert schemas["foxglove.SceneUpdate"] == schemas["foxglove.PosesInFrame"] == "jsonschema"
        counts = {}
        for _, channel, _ in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
        se = np.zeros(3)
        # The numeric channels are CDR: mcap-ros2-support decodes them.
        for _, channel, _, m in reader.iter_decoded_messages(topics=["/joint_state"]):
            assert channel.message_encoding == "cdr"
            se += (np.array(m.q_ref) - np.array(m.q)) ** 2
        # The 3-D view stays JSON.
        for _, _, message in reader.iter_messages(topics=["/robot"]):
            assert json.loads(message.data)["entities"][0]["id"] == "delta"
    assert counts["/joint_state"] == 1000
    assert np.allclose(np.sqrt(se / 1000), res["rmse_joint_rad"], rtol=1e-12)


def test_simulate_rejects_bad_input():
    with pytest.raises(ValueError, match="unknown controller `lqr`"):
        slit2fnn.simulate(controller="lqr")
    with pytest.raises(ValueError, match="unknown trajectory"):
        slit2fnn.simulate(trajectory="square")
    with pytest.raises(ValueError, match="payload"):
        slit2fnn.simulate(payload=-1.0)
    with pytest.raises(ValueError, match="dt_s"):
        slit2fnn.simulate(dt=0.0)
    with pytest.raises(TypeError, match="robot"):
        slit2fnn.simulate(robot=42)
    with pytest.raises(ValueError, match="controller_config"):
        slit2fnn.simulate(controller_config={"pdd": {}})
    with pytest.raises(ValueError, match="does not exist"):
        slit2fnn.simulate(duration=0.1, mcap="/no/such/dir/run.mcap")
    with pytest.raises(ValueError, match="none, lz4 or zstd"):
        slit2fnn.simulate(duration=0.1, mcap=str(Path("/tmp") / "x.mcap"), log_compression="gzip")
    r = slit2fnn.simulate(
        duration=0.5,
        robot={"arm_mass_kg": 1.5},
        controller_config={"pd": {"kp": 100.0}},
        controller="pd",
        noise=1e-4,
        seed=3,
    )
    assert r["duration_s"] == 0.5
