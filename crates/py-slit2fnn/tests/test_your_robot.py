"""Your own robot: ``slit2fnn.Joints`` for any number of joints, and
``slit2fnn.mujoco.track`` on models no one on the project wrote (the
``reacher`` and ``pusher`` arms that the gymnasium package ships) and on
the project's own exported Delta (a closed chain)."""

import math
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import slit2fnn

mujoco = pytest.importorskip("mujoco")
gymnasium = pytest.importorskip("gymnasium")
track_mod = pytest.importorskip("slit2fnn.mujoco")

ASSETS = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets")
REACHER = os.path.join(ASSETS, "reacher.xml")
PUSHER = os.path.join(ASSETS, "pusher.xml")


# --- Joints ---------------------------------------------------------------


def same_states(a, b):
    """Two lists of per-joint states hold the same values, bit for bit."""
    return len(a) == len(b) and all(
        x.keys() == y.keys() and all(np.array_equal(x[k], y[k]) for k in x) for x, y in zip(a, b)
    )


@pytest.mark.parametrize("n", [1, 2, 3, 5, 7, 8])
def test_joints_step_as_each_joint_alone_bit_for_bit(n):
    kp = [60.0 + 5 * k for k in range(n)]
    joints = slit2fnn.Joints(n, kp=kp, beta=1.5)
    alone = [slit2fnn.Slit2fnn(kp=kp[k], beta=1.5) for k in range(n)]
    rng = np.random.default_rng(n)
    for step in range(300):
        e, de = 0.05 * rng.standard_normal(n), 0.5 * rng.standard_normal(n)
        sat = rng.random(n) > 0.95
        if step % 3 == 2:
            fb = 10 * rng.standard_normal(n)
            got = joints.step_feedback(e, de, fb, 1e-3, sat)
            want = [a.step_feedback(e[k], de[k], fb[k], 1e-3, bool(sat[k])) for k, a in enumerate(alone)]
            assert got.tolist() == want
        else:
            q, qd = rng.standard_normal(n), rng.standard_normal(n)
            if step % 3 == 0:
                tau, tau_pd, tau_nn = joints.step(e, de, 1e-3, sat)
            else:
                tau, tau_pd, tau_nn = joints.step_states(q - e, qd - de, q, qd, 1e-3, sat)
                e, de = q - (q - e), qd - (qd - de)
            for k, a in enumerate(alone):
                assert (tau[k], tau_pd[k], tau_nn[k]) == a.step(e[k], de[k], 1e-3, bool(sat[k]))
    assert same_states(joints.state, [a.state for a in alone])
    assert joints.guard_counts == [a.guard_counts for a in alone]


def test_joints_state_round_trips_and_a_bad_state_changes_nothing():
    j = slit2fnn.Joints(5)
    for _ in range(200):
        j.step(np.full(5, 0.02), np.full(5, -0.1), 1e-3)
    saved = j.state
    other = slit2fnn.Joints(5)
    other.load_state(saved)
    assert same_states(other.state, saved)
    assert (
        other.step(np.full(5, 0.01), np.zeros(5), 1e-3)[0].tolist()
        == j.step(np.full(5, 0.01), np.zeros(5), 1e-3)[0].tolist()
    )
    before = other.state
    broken = [dict(s) for s in saved]
    broken[3]["q"] = 2.0
    with pytest.raises(ValueError, match=r"state\[3\]"):
        other.load_state(broken)
    assert same_states(other.state, before)
    with pytest.raises(ValueError, match="one per joint expected"):
        other.load_state(saved[:4])


def test_joints_bad_input_is_one_clear_line():
    j = slit2fnn.Joints(3)
    with pytest.raises(ValueError, match=r"`e` has 2 values, one per joint expected \(3\)"):
        j.step([0.0, 0.0], [0.0, 0.0, 0.0], 1e-3)
    with pytest.raises(ValueError, match="joint 1: .*`e`"):
        j.step([0.0, math.nan, 0.0], [0.0, 0.0, 0.0], 1e-3)
    with pytest.raises(ValueError, match="dt"):
        j.step([0.0] * 3, [0.0] * 3, 0.0)
    with pytest.raises(ValueError, match=r"n = 0 joints is outside 1\.\.="):
        slit2fnn.Joints(0)
    with pytest.raises(ValueError, match="controller"):
        slit2fnn.Joints(2, "pd")
    with pytest.raises(ValueError, match=r"`kp` has 2 values, one per joint expected \(3\)"):
        slit2fnn.Joints(3, kp=[1.0, 2.0])
    with pytest.raises(ValueError, match="joint 2: .*kp"):
        slit2fnn.Joints(3, kp=[1.0, 2.0, -3.0])
    with pytest.raises(ValueError, match=r"`guards.f_max` has 1 values"):
        slit2fnn.Joints(3, guards={"f_max": [1.0]})


# --- track on reacher and pusher -----------------------------------------


def circle(n, amp, period, path=None, actuators=None):
    """A sine per joint (``slit2fnn.mujoco.Sines``), about 0 without a model."""
    if path is not None:
        return track_mod.Sines(path, amp, period, actuators)

    def ref(t):
        ph = 2 * np.pi * (t / period - np.arange(n) / n)
        w = 2 * np.pi / period
        return amp * np.sin(ph), amp * w * np.cos(ph), -amp * w * w * np.sin(ph)

    return ref


def check_run(r, plant_hi):
    for key in ("q", "qd", "tau", "ctrl"):
        assert np.isfinite(r[key]).all(), key
    assert (np.abs(r["ctrl"]) <= plant_hi + 1e-12).all()


@pytest.mark.parametrize(
    "path, joints, amp",
    [(REACHER, 2, 0.5), (PUSHER, 7, 0.2)],
    ids=["reacher", "pusher"],
)
def test_track_on_models_no_one_on_the_project_wrote(path, joints, amp):
    ref = circle(joints, amp, 2.0, path)
    runs = {c: track_mod.track(path, ref, c, duration=6.0) for c in ("pd", "slit2fnn", "computed_torque")}
    m = mujoco.MjModel.from_xml_path(path)
    hi = m.actuator_ctrlrange[:, 1]
    for name, r in runs.items():
        assert r["q"].shape == (600, joints), name
        check_run(r, hi)
    pd, slit, ct = (runs[c]["rmse_after_takeover_mean_rad"] for c in ("pd", "slit2fnn", "computed_torque"))
    print(
        f"\n[track] {os.path.basename(path)}: after-takeover mean RMSE pd {pd * 1e3:.2f}, slit2fnn {slit * 1e3:.2f}, computed torque {ct * 1e3:.2f} mrad"
    )
    # The model-based baseline with the true model beats PD; SLIT2FNN with
    # the same gains is no worse than PD.
    assert ct < pd
    assert slit < pd * 1.02
    # PD's numbers are a plain PD: recomputed from the logged arrays.
    r = runs["pd"]
    s = track_mod.default_settings(path, ref, duration=6.0)
    e, de = r["q_ref"] - r["q"], r["qd_ref"] - r["qd"]
    np.testing.assert_allclose(r["tau"], np.asarray(s["kp"]) * e + np.asarray(s["kd"]) * de, rtol=1e-12)


def test_track_drives_only_the_named_actuators():
    ref = circle(1, 0.3, 2.0)
    r = track_mod.track(REACHER, ref, "pd", duration=1.0, actuators=[1])
    assert r["q"].shape == (100, 1) and r["joints"] == ["joint1"]
    r2 = track_mod.track(REACHER, ref, "pd", duration=1.0, actuators=[1], kp=1.0, kd=0.1)
    assert r2["rmse_mean_rad"] > r["rmse_mean_rad"]


def test_track_takes_arrays_with_and_without_time_and_substeps():
    ref = circle(2, 0.4, 2.0)
    t = np.arange(200) * 0.01
    q = np.array([ref(x)[0] for x in t])
    a = track_mod.track(REACHER, q, "pd")
    b = track_mod.track(REACHER, np.column_stack([t, q]), "pd", duration=1.98)
    assert a["q"].shape == (200, 2) and b["q"].shape == (198, 2)
    np.testing.assert_allclose(a["q_ref"][:198], b["q_ref"], atol=1e-12)
    c = track_mod.track(REACHER, ref, "pd", duration=1.0, control_dt=0.02)
    assert c["q"].shape == (50, 2) and c["dt"] == 0.02


def test_a_users_controller_runs_in_the_loop():
    calls = []

    def mine(t, q, qd, q_ref, qd_ref, qdd_ref):
        calls.append(t)
        return 0.5 * (q_ref - q) + 0.05 * (qd_ref - qd)

    r = track_mod.track(REACHER, circle(2, 0.3, 2.0), mine, duration=0.5)
    assert len(calls) == 50 and r["controller"] == "mine"


# --- the project's Delta through track -----------------------------------


def test_the_delta_through_track_matches_the_native_run():
    robot = slit2fnn.DeltaRobot()
    ours = slit2fnn.sim1()
    q_ref, qd_ref = np.asarray(ours["q_ref"]), np.asarray(ours["qd_ref"])
    x0 = robot.forward_kinematics(np.zeros(3))

    def ref(t):
        k = min(int(round(t / 1e-3)), len(q_ref) - 1)
        return q_ref[k], qd_ref[k], np.zeros(3)

    def platform(m, d):
        # At rest on the circle's start, as the native run starts.
        d.qpos[3:] = robot.forward_kinematics(q_ref[0]) - x0
        d.qvel[:] = 0.0

    r = track_mod.track(
        robot.to_mjcf(),
        ref,
        "slit2fnn",
        duration=len(q_ref) * 1e-3,
        initial=platform,
        start_on_reference=True,
        kp=80.0,
        kd=5.0,
        beta=2.0,
        c0_e=0.05,
        c0_de=0.5,
        guards={"f_max": 100.0},
    )
    rel = np.abs(r["rmse_rad"] / np.asarray(ours["rmse_joint_rad"]) - 1)
    print(f"\n[track] Delta sim 1 SLIT2FNN: track / native joint RMSE - 1 = {rel}")
    assert rel.max() < 0.01, rel


# --- docs/YOUR_ROBOT.md ------------------------------------------------------

ROOT = Path(__file__).resolve().parents[3]


def test_the_docs_code_runs_as_written(tmp_path, monkeypatch):
    doc = (ROOT / "docs" / "YOUR_ROBOT.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", doc, re.S)
    assert len(blocks) == 3
    monkeypatch.chdir(tmp_path)
    scope = {}
    for k, code in enumerate(blocks):
        exec(compile(code, f"docs/YOUR_ROBOT.md block {k}", "exec"), scope)
    assert scope["r"]["q"].shape == (600, 7)
    assert scope["best"]["value"] < scope["best"]["default"]
    assert (tmp_path / "pusher.journal").is_file()
    assert (tmp_path / "pusher.mcap").is_file()


def test_the_docs_results_table_is_what_its_command_prints():
    doc = (ROOT / "docs" / "YOUR_ROBOT.md").read_text()
    out = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "your-robot-table")], capture_output=True, text=True, check=True
    ).stdout
    table = [line for line in out.splitlines() if line.startswith("|")]
    assert len(table) == 2 + 3 * 6
    for line in table:
        assert line in doc, f"docs/YOUR_ROBOT.md lacks (or has another) row: {line}"


# --- bad input -------------------------------------------------------------

NO_MOTOR = """<mujoco><worldbody><body><joint name="h" type="hinge"/><geom size=".1" mass="1"/></body></worldbody>
<actuator><position name="servo" joint="h" kp="10"/></actuator></mujoco>"""
NO_ACTUATOR = (
    """<mujoco><worldbody><body><joint name="h" type="hinge"/><geom size=".1" mass="1"/></body></worldbody></mujoco>"""
)
BALL = """<mujoco><worldbody><body><joint name="b" type="ball"/><geom size=".1" mass="1"/></body></worldbody>
<actuator><motor name="m" joint="b"/></actuator></mujoco>"""


@pytest.mark.parametrize(
    "model, reference, kwargs, message",
    [
        (NO_ACTUATOR, np.zeros((10, 1)), {}, "no actuators"),
        (NO_MOTOR, np.zeros((10, 1)), {}, "'servo' is not a motor"),
        (BALL, np.zeros((10, 1)), {}, "'b', a ball joint"),
        (REACHER, np.zeros((10, 4)), {}, r"shape \(10, 4\)"),
        (REACHER, np.zeros((1, 2)), {}, "N ≥ 2"),
        (REACHER, np.array([[0.0, 0.0], [np.nan, 0.0], [0.0, 0.0]]), {}, "not finite at t = 0.01 s, joint 0"),
        (REACHER, np.zeros((10, 2)), {"duration": 1.0}, "needs 100 reference rows"),
        (REACHER, np.full((10, 2), 3.5), {}, r"leaves joint 'joint1''s range \[-3, 3\] at t = 0 s"),
        (REACHER, np.zeros((10, 2)), {"actuators": ["nope"]}, "no actuator named 'nope'"),
        (REACHER, np.zeros((10, 2)), {"actuators": [5]}, r"index 5 is outside 0\.\.1"),
        (REACHER, np.zeros((10, 2)), {"control_dt": 0.015}, "not a whole number"),
        (REACHER, np.zeros((10, 2)), {"wobble": 1.0}, "wobble"),
        (REACHER, np.zeros((10, 2)), {"kp": [1.0]}, r"`kp` has 1 values, one per joint expected \(2\)"),
        ("/nonexistent/robot.xml", np.zeros((10, 2)), {}, "is not a file"),
        (
            slit2fnn.DeltaRobot().to_mjcf(),
            np.zeros((10, 3)),
            {"controller": "computed_torque"},
            "equality constraints",
        ),
    ],
)
def test_bad_input_is_one_clear_line_before_the_run(model, reference, kwargs, message):
    controller = kwargs.pop("controller", "pd" if "wobble" in kwargs else "slit2fnn")
    with pytest.raises(ValueError, match=message) as e:
        track_mod.track(model, reference, controller, **kwargs)
    assert "\n" not in str(e.value)


def test_a_state_that_becomes_non_finite_stops_with_the_time_and_joint():
    unstable = """<mujoco><option timestep="0.01"/><worldbody><body><joint name="h" type="hinge"/>
    <geom size=".1" mass="0.001"/></body></worldbody><actuator><motor name="m" joint="h"/></actuator></mujoco>"""
    with pytest.raises(FloatingPointError, match=r"non-finite at t = .* s, joint 'h'"):
        track_mod.track(unstable, np.full((400, 1), 0.5), "pd", kp=1e9, kd=0.0, start_on_reference=False)
    # Unstable at the second step (found by the time check, the first by
    # the warning counters): the time is that step's.
    with pytest.raises(FloatingPointError, match=r"non-finite at t = 0\.\d+ s, joint 'h'"):
        track_mod.track(unstable, np.full((400, 1), 0.5), "pd", kp=5e3, kd=0.0, start_on_reference=False)


# --- the Gymnasium environment on a MuJoCo model ---------------------------


def test_the_mujoco_environment_passes_gymnasiums_checker_and_tracks_as_track():
    import slit2fnn.envs as senvs
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make(senvs.MUJOCO_ENV_ID, model=REACHER, normalize_action=True, residual="slit2fnn", duration=1.0)
    check_env(env.unwrapped)
    # A zero residual action: the episode is track's run of the same
    # controller, step for step.
    env = senvs.MujocoTrackingEnv(PUSHER, duration=2.0, residual="slit2fnn")
    obs, info = env.reset(seed=3)
    n = 7
    q = [obs[:n]]
    done = False
    while not done:
        obs, reward, terminated, truncated, info = env.step(np.zeros(n))
        assert reward <= 0 and not terminated
        done = truncated
        if not done:
            q.append(obs[:n])
    r = track_mod.track(PUSHER, track_mod.Sines(PUSHER, 0.2, 2.0), "slit2fnn", duration=2.0)
    np.testing.assert_array_equal(np.array(q), r["q"])
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(n))
    with pytest.raises(ValueError, match="7 finite joint torques"):
        env.reset()
        env.step(np.zeros(3))
    with pytest.raises(ValueError, match="residual"):
        senvs.MujocoTrackingEnv(PUSHER, residual="mpc")


def test_ctrl_c_stops_a_long_run_promptly_and_restores_mujocos_warning_handler():
    import signal
    import time

    code = f"""
import sys, mujoco, slit2fnn.mujoco as smj
# "ready" as the loop starts: the run (300,000 periods, about 2 s here)
# is under way when the signal comes.
ready = lambda m, d: print("ready", flush=True)
try:
    smj.track({PUSHER!r}, smj.Sines({PUSHER!r}), "slit2fnn", duration=3000.0, initial=ready)
except KeyboardInterrupt:
    print("interrupted", mujoco.get_mju_user_warning() is None, flush=True)
    sys.exit(3)
"""
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(0.3)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    assert p.returncode == 3, (out, err)
    assert out.strip() == "interrupted True"
    assert time.monotonic() - t0 < 5
