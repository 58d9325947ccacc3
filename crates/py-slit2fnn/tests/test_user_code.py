"""Controllers and references written in Python, in the same Rust loop as
the built-in ones: equal to them where they compute the same thing, their
errors raised as they are, Ctrl-C still stopping the run."""

import os
import signal
import threading
import traceback

import numpy as np
import pytest
import slit2fnn


class MyPd:
    """PD written in Python, with the built-in PD's gains."""

    name = "my-pd"

    def __init__(self):
        self.calls = self.resets = 0

    def reset(self):
        self.resets += 1

    def step(self, t, q, qd, q_ref, qd_ref, qdd_ref):
        self.calls += 1
        return 80.0 * (q_ref - q) + 5.0 * (qd_ref - qd)


def test_a_python_controller_equals_the_builtin_one_to_the_bit():
    c = MyPd()
    mine = slit2fnn.simulate(preset="sim3", controller=c)
    builtin = slit2fnn.simulate(preset="sim3", controller="pd")
    assert mine["controller"] == "my-pd" and c.calls == 8000 and c.resets == 1
    assert mine["rmse_joint_rad"] == builtin["rmse_joint_rad"]
    for k in ("q", "qd", "tau", "x"):
        assert np.array_equal(mine[k], builtin[k]), k
    assert mine["spec"]["controller"] == {"kind": "external"}
    # A plain function, returning a tuple, works the same.
    f = lambda t, q, qd, qr, qdr, qddr: tuple(80.0 * (qr - q) + 5.0 * (qdr - qd))  # noqa: E731
    assert slit2fnn.simulate(preset="sim3", controller=f)["rmse_joint_rad"] == builtin["rmse_joint_rad"]
    # Sim 2: PD alone first, then the caller's controller.
    s2 = slit2fnn.simulate(preset="sim2", duration=10.0, controller=MyPd())
    assert s2["controller"] == "pd+my-pd"


def test_builtin_controllers_with_their_own_settings():
    joint = slit2fnn.Slit2fnn(beta=3.0, mfs_e=3)
    a = slit2fnn.simulate(preset="sim1", controller=joint)
    b = slit2fnn.simulate(preset="sim1", controller={"kind": "slit2fnn", "mfs_e": 3, "it2fnn": {"beta": 3.0}})
    assert a["rmse_joint_rad"] == b["rmse_joint_rad"] and a["spec"]["controller"]["it2fnn"]["beta"] == 3.0
    assert slit2fnn.simulate(preset="sim1", controller=slit2fnn.T1fnn())["controller"] == "t1fnn"
    pid = slit2fnn.simulate(preset="sim1", controller={"kind": "pid", "ki": 300.0})
    assert pid["controller"] == "pid" and pid["spec"]["controller"]["ki"] == 300.0


def test_errors_in_user_code_stop_the_run_with_that_exception(tmp_path):
    def buggy(t, q, qd, q_ref, qd_ref, qdd_ref):
        if t > 0.5:
            raise ZeroDivisionError("my bug")
        return [0.0, 0.0, 0.0]

    log = tmp_path / "run.mcap"
    with pytest.raises(ZeroDivisionError, match="my bug") as e:
        slit2fnn.simulate(preset="sim1", controller=buggy, mcap=log)
    assert "buggy" in "".join(traceback.format_tb(e.value.__traceback__))
    assert not log.exists(), "a failed run leaves no log"
    with pytest.raises(ValueError, match=r"step 101 \(t = 0.101 s\).*NaN"):
        slit2fnn.simulate(preset="sim1", controller=lambda t, *a: [float("nan")] * 3 if t > 0.1 else [0.0] * 3)
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        slit2fnn.simulate(preset="sim1", controller=lambda t, *a: np.zeros(2))
    with pytest.raises(ValueError, match="3 finite torques"):
        slit2fnn.simulate(preset="sim1", controller=lambda t, *a: "abc")
    with pytest.raises(TypeError, match="step"):
        slit2fnn.simulate(preset="sim1", controller=42)
    with pytest.raises(TypeError, match="only data"):
        slit2fnn.run_spec(controller=MyPd())


def circle(t):
    """Eq. (62) written in Python."""
    w, ph = np.pi / 2, np.pi
    s, c = np.sin(w * t + ph), np.cos(w * t + ph)
    return (
        [0.1 * c + 0.1, 0.1 * s, -0.6769],
        [-0.1 * w * s, 0.1 * w * c, 0.0],
        [-0.1 * w * w * c, -0.1 * w * w * s, 0.0],
    )


def test_references_written_in_python():
    builtin = slit2fnn.simulate(preset="sim1", controller="pd")
    f = slit2fnn.simulate(preset="sim1", controller="pd", trajectory=circle)
    assert np.allclose(f["rmse_joint_rad"], builtin["rmse_joint_rad"], rtol=1e-9)
    assert f["spec"]["trajectory"] == {"kind": "external"}
    # Points at the control period, and with a time column: splines through
    # them, close to the circle they sample.
    pts = slit2fnn.simulate(preset="sim1", controller="pd", trajectory=builtin["x_ref"])
    assert np.allclose(pts["rmse_joint_rad"], builtin["rmse_joint_rad"], rtol=1e-4)
    assert pts["spec"]["trajectory"]["kind"] == "waypoints"
    timed = np.column_stack([builtin["t"][::10], builtin["x_ref"][::10]])
    tp = slit2fnn.simulate(preset="sim1", controller="pd", trajectory=timed)
    assert np.allclose(tp["rmse_joint_rad"], builtin["rmse_joint_rad"], rtol=1e-3)
    # Checked against the workspace before the run: when and where.
    far = lambda t: ([0.1 + t, 0.0, -0.6769], [1.0, 0.0, 0.0], [0.0, 0.0, 0.0])  # noqa: E731
    with pytest.raises(ValueError, match=r"leaves the workspace at t = "):
        slit2fnn.simulate(preset="sim1", controller="pd", trajectory=far)
    with pytest.raises(ValueError, match="leaves the workspace"):
        slit2fnn.simulate(preset="sim1", trajectory=np.array([[0, 0, -0.6769], [0.9, 0, -0.6769]]), dt=0.5)

    def broken(t):
        raise KeyError("no such point")

    with pytest.raises(KeyError, match="no such point"):
        slit2fnn.simulate(preset="sim1", trajectory=broken)
    with pytest.raises(ValueError, match=r"\(x, xd, xdd\)"):
        slit2fnn.simulate(preset="sim1", trajectory=lambda t: 3.0)
    with pytest.raises(TypeError, match=r"\(N, 3\)"):
        slit2fnn.simulate(preset="sim1", trajectory=np.zeros((5, 2)))


def test_ctrl_c_stops_a_run_with_python_code_and_keeps_a_valid_log(tmp_path):
    from mcap.reader import make_reader

    log = tmp_path / "long.mcap"
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        slit2fnn.simulate(duration=600.0, controller=MyPd(), mcap=log)
    with open(log, "rb") as f:
        n = sum(1 for _ in make_reader(f).iter_messages(topics=["/joint_state"]))
    assert 0 < n < 600_000


def test_a_log_of_a_python_controller_says_it_cannot_be_replayed(tmp_path):
    log = tmp_path / "mine.mcap"
    slit2fnn.simulate(preset="sim1", duration=0.5, controller=MyPd(), mcap=log)
    with pytest.raises(ValueError, match="caller's own controller"):
        slit2fnn.simulate(log)
    # With the controller given again, it replays.
    again = slit2fnn.simulate(log, controller=MyPd())
    assert again["duration_s"] == 0.5


def test_compare_gives_the_cli_numbers(tmp_path):
    import json
    import subprocess

    from test_slit2fnn import cli

    rows = slit2fnn.compare(["pd", "slit2fnn", MyPd()], ["sim1", slit2fnn.run_spec(preset="sim3")])
    assert [(r["scenario"], r["controller"]) for r in rows] == [
        ("sim1", "pd"),
        ("sim1", "slit2fnn"),
        ("sim1", "my-pd"),
        ("sim3", "pd"),
        ("sim3", "slit2fnn"),
        ("sim3", "my-pd"),
    ]
    assert rows[0]["rmse_joint_rad"] == rows[2]["rmse_joint_rad"], "a Python PD equals the built-in one"
    out = tmp_path / "cmp.json"
    subprocess.run(
        [cli(), "compare", "--preset", "sim1", "--controllers", "pd,slit2fnn", "--json", str(out)],
        check=True,
        capture_output=True,
    )
    for a, b in zip(json.loads(out.read_text()), rows[:2]):
        assert a["rmse_joint_rad"] == b["rmse_joint_rad"] and a["takeover_time_s"] == b["takeover_time_s"]
    # Keywords apply to every scenario (a shortened preset is named after its
    # trajectory).
    short = slit2fnn.compare(["pd"], ["sim1"], duration=0.5)
    assert short[0]["duration_s"] == 0.5 and short[0]["scenario"] == "circle"


def test_what_was_learned_is_visible():
    r = slit2fnn.simulate(preset="sim1")
    start, end = r["network_start"], r["network_end"]
    assert len(start) == len(end) == 3
    assert start[0]["q"] == 0.5 and start[0]["f"] == [[0.0, 0.0], [0.0, 0.0]]
    assert end[0]["f"] != start[0]["f"]
    assert "network_end" not in slit2fnn.simulate(preset="sim1", controller="pd")
    # The curves are the MFs of docs/MODEL.md section 2, written here again.
    curves = slit2fnn.membership_curves(end[1], "e", n=101)
    assert curves["lower"].shape == curves["upper"].shape == (2, 101)
    x = curves["x"]
    for k, m in enumerate(end[1]["mf_e"]):
        s = (-1.0) ** (k + 1)
        lower = np.clip((m["c_lower"] - m["alpha_lower"] + s * x) / (2 * m["c_lower"]), 0, 1)
        upper = np.clip((m["c_upper"] + m["alpha_upper"] + s * x) / (2 * m["c_upper"]), 0, 1)
        assert np.allclose(curves["lower"][k], lower, atol=1e-15)
        assert np.allclose(curves["upper"][k], upper, atol=1e-15)
    assert np.all(curves["lower"] <= curves["upper"] + 1e-15)
    with pytest.raises(ValueError, match="input"):
        slit2fnn.membership_curves(end[1], "x")


def test_the_curves_of_a_controller_are_those_of_its_state_in_a_run():
    # A Slit2fnn's curves are those of the same network as a run reports it.
    j = slit2fnn.Slit2fnn(c0_e=0.3)
    for _ in range(50):
        j.step(0.05, -0.2, 1e-3)
    s = j.state
    view = {
        "mf_e": [
            dict(
                c_lower=s["c_e_lower"][k],
                c_upper=s["c_e_upper"][k],
                alpha_lower=s["alpha_e_lower"][k],
                alpha_upper=s["alpha_e_upper"][k],
            )
            for k in range(2)
        ],
        "mf_de": [
            dict(
                c_lower=s["c_de_lower"][k],
                c_upper=s["c_de_upper"][k],
                alpha_lower=s["alpha_de_lower"][k],
                alpha_upper=s["alpha_de_upper"][k],
            )
            for k in range(2)
        ],
        "f": s["f"].tolist(),
        "q": s["q"],
    }
    for inp in ("e", "de"):
        a, b = slit2fnn.membership_curves(j, inp, n=51), slit2fnn.membership_curves(view, inp, n=51)
        for k in ("x", "lower", "upper"):
            assert np.array_equal(a[k], b[k])
    assert slit2fnn.membership_curves(j, x=np.array([0.0, 0.1]))["lower"].shape == (2, 2)


def test_compare_takes_one_controller_and_one_scenario_as_lists_of_one():
    one = slit2fnn.compare("pd", "sim1", duration=0.02)
    listed = slit2fnn.compare(["pd"], ["sim1"], duration=0.02)
    assert [r["controller"] for r in one] == ["pd"]
    assert [r["rmse_joint_rad"] for r in one] == [r["rmse_joint_rad"] for r in listed]
