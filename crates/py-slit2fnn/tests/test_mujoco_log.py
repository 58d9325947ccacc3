"""The MCAP log of ``slit2fnn.mujoco.track`` (``mcap=``): read back with
``mcap-ros2-support`` (an independent CDR decoder), every period's
channels equal the result's arrays; the 3-D scene puts the model's geoms
where MuJoCo's own kinematics puts them; the events say the takeovers; a
Ctrl-C leaves the log of the periods taken, a failed run nothing; bad
paths are said before the run."""

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
gymnasium = pytest.importorskip("gymnasium")
smj = pytest.importorskip("slit2fnn.mujoco")
from mcap.reader import make_reader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402

ASSETS = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets")
PUSHER = os.path.join(ASSETS, "pusher.xml")


def read(path):
    """(metadata, {topic: [(log_time_ns, decoded or JSON message)]})."""
    out = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
        for _, channel, message, decoded in reader.iter_decoded_messages(topics=["/joint_state", "/torque"]):
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(topics=["/robot", "/events"]):
            out.setdefault(channel.topic, []).append((message.log_time, json.loads(message.data)))
    return meta, out


@pytest.mark.parametrize("compression", [None, "zstd"])
def test_the_log_holds_every_period_as_the_result_does(tmp_path, compression):
    path = tmp_path / "pusher.mcap"
    ref = smj.Sines(PUSHER, 0.2, 2.0)
    r = smj.track(PUSHER, ref, "slit2fnn", duration=2.0, mcap=path, log_compression=compression)
    meta, topics = read(path)
    run = meta["run"]
    assert run["joints"].split(",") == r["joints"] and run["controller"] == "slit2fnn"
    assert run["model"] == PUSHER
    steps, n = r["q"].shape
    assert steps == 200 and n == 7
    js, tq = topics["/joint_state"], topics["/torque"]
    assert len(js) == len(tq) == steps
    gear = smj.Plant(smj.load_model(PUSHER)).gear
    for k, ((t_js, m), (t_tq, u)) in enumerate(zip(js, tq)):
        assert t_js == t_tq == round(r["t"][k] * 1e9)
        assert list(m.q) == list(r["q"][k]) and list(m.qd) == list(r["qd"][k])
        assert list(m.q_ref) == list(r["q_ref"][k]) and list(m.qd_ref) == list(r["qd_ref"][k])
        assert list(m.error) == list(r["q_ref"][k] - r["q"][k])
        assert list(u.tau) == list(r["tau"][k]) and list(u.tau_nn) == list(r["tau_nn"][k])
        assert list(u.applied) == list(r["ctrl"][k] * gear)
        assert list(u.saturated) == list(r["saturated"][k])
        # The schema's own statement: tau = tau_pd - tau_nn.
        np.testing.assert_allclose(u.tau, np.array(u.tau_pd) - np.array(u.tau_nn), rtol=0, atol=1e-12)
    # The scene at 50 Hz (one frame every 2 periods of 10 ms), each frame's
    # geoms as MuJoCo's kinematics places them at the reference's start.
    scene = topics["/robot"]
    assert len(scene) == 100
    m = smj.load_model(PUSHER)
    d = mujoco.MjData(m)
    plant = smj.Plant(m)
    d.qpos[plant.qpos] = r["q_ref"][0]
    mujoco.mj_kinematics(m, d)
    first = scene[0][1]["entities"]
    # The world's geoms once, then the moving ones at every frame.
    assert [e["id"] for e in first] == ["world", "model", "reference"]
    assert all([e["id"] for e in f["entities"]] == ["model", "reference"] for _, f in scene[1:])
    shown = [g for g in range(m.ngeom) if m.geom_group[g] <= 2 and m.geom_rgba[g][3] > 0]
    placed = [p["pose"]["position"] for e in first[:2] for kind in ("cubes", "spheres", "cylinders") for p in e[kind]]
    assert len(placed) == len(shown)
    got = sorted(tuple(round(p[a], 9) for a in "xyz") for p in placed)
    want = sorted(tuple(round(float(x), 9) for x in d.geom_xpos[g]) for g in shown)
    assert got == want
    for _, frame in scene:
        for e in frame["entities"]:
            for kind in ("cubes", "spheres", "cylinders"):
                for p in e[kind]:
                    q = p["pose"]["orientation"]
                    assert abs(np.linalg.norm([q["x"], q["y"], q["z"], q["w"]]) - 1.0) < 1e-9
    # One takeover event per joint that took over, at its time.
    events = topics.get("/events", [])
    took = [(t, e) for t, e in events if e["kind"] == "takeover"]
    assert len(took) == sum(x is not None for x in r["takeover_s"])
    for t, e in took:
        assert any(x is not None and round(x * 1e9) == t for x in r["takeover_s"]), e


def test_quaternions_are_mujocos():
    from slit2fnn._mujoco_log import quaternions

    rng = np.random.default_rng(7)
    q = rng.normal(size=(500, 4))
    # Rotations near the identity and by half turns too (a small w).
    q[:20] = [0.0, 0.0, 0.0, 1.0] + 1e-9 * q[:20]
    q[20:40, 3] = 1e-12
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    mats = np.empty((len(q), 9))
    for k, (x, y, z, w) in enumerate(q):
        mujoco.mju_quat2Mat(mats[k], np.array([w, x, y, z]))
    got = quaternions(mats)
    for k in range(len(q)):
        wxyz = np.empty(4)
        mujoco.mju_mat2Quat(wxyz, mats[k])
        want = wxyz[[1, 2, 3, 0]]
        # q and -q are the same rotation.
        assert min(np.abs(got[k] - want).max(), np.abs(got[k] + want).max()) < 1e-7, k


def test_ctrl_c_leaves_the_log_of_the_periods_taken(tmp_path):
    path = tmp_path / "long.mcap"
    code = f"""
import sys, slit2fnn.mujoco as smj
ready = lambda m, d: print("ready", flush=True)
try:
    smj.track({PUSHER!r}, smj.Sines({PUSHER!r}), "pd", duration=3000.0, mcap={str(path)!r}, initial=ready)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(3)
"""
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(0.3)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert p.returncode == 3 and out.strip() == "interrupted", (out, err)
    _, topics = read(path)
    js = topics["/joint_state"]
    assert 0 < len(js) < 300_000, "stopped before the end"
    # Consecutive periods from the start, the interruption said at the last.
    assert [t for t, _ in js[:3]] == [0, 10_000_000, 20_000_000]
    stop = [e for _, e in topics["/events"] if e["kind"] == "interrupted"]
    assert len(stop) == 1 and topics["/events"][-1][0] == js[-1][0]
    assert list(os.listdir(tmp_path)) == ["long.mcap"]


UNSTABLE = """<mujoco><option timestep="0.01"/><worldbody><body><joint name="h" type="hinge"/>
<geom size=".1" mass="0.001"/></body></worldbody><actuator><motor name="m" joint="h"/></actuator></mujoco>"""


def test_a_failed_run_leaves_nothing_and_bad_paths_are_said_before_the_run(tmp_path):
    path = tmp_path / "run.mcap"
    with pytest.raises(FloatingPointError):
        smj.track(UNSTABLE, np.full((400, 1), 0.5), "pd", kp=1e9, kd=0.0, start_on_reference=False, mcap=path)
    assert list(os.listdir(tmp_path)) == []
    ref = np.zeros((100, 1))
    model = tmp_path / "robot.xml"
    model.write_text(UNSTABLE)
    before = model.read_text()
    cases = [
        ({"mcap": tmp_path / "no" / "such" / "run.mcap"}, "run.mcap"),
        ({"mcap": tmp_path}, "folder"),
        ({"mcap": model}, "robot.xml"),
        ({"mcap": path, "log_compression": "gzip"}, "none, lz4 or zstd"),
        ({"log_compression": "lz4"}, "give mcap= too"),
    ]
    for kwargs, says in cases:
        t0 = time.monotonic()
        with pytest.raises(ValueError, match=says) as e:
            smj.track(str(model), ref, "pd", **kwargs)
        assert "\n" not in str(e.value)
        assert time.monotonic() - t0 < 5
    assert model.read_text() == before
    assert sorted(os.listdir(tmp_path)) == ["robot.xml"]
    with pytest.raises(ValueError, match="several controllers"):
        smj.compare(str(model), ["pd", "pid"], ref, mcap=path)
    from slit2fnn import tune

    with pytest.raises(ValueError, match="many trials"):
        tune.Mujoco(str(model), ref, "pd", mcap=path)
