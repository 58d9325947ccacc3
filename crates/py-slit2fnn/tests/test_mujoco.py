"""The robot exported to MuJoCo (``DeltaRobot.to_mjcf``) checked against
MuJoCo itself: an independent simulator of the same closed chain.

MuJoCo solves the constrained dynamics of arms, tendons held at the forearm
length by equality constraints and a sliding platform; the project uses
Codourey's closed form (paper Eqs. 2–4). The two must agree.
"""

import os
import re
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
import slit2fnn

mujoco = pytest.importorskip("mujoco")

KP, KD = 80.0, 5.0


def load(xml, timestep=None, integrator=None):
    m = mujoco.MjModel.from_xml_string(xml)
    if timestep is not None:
        m.opt.timestep = timestep
    if integrator is not None:
        m.opt.integrator = getattr(mujoco.mjtIntegrator, "mjINT_" + integrator)
    return m, mujoco.MjData(m)


def place(robot, d, q, qd=None):
    """The MuJoCo state of joint angles q, rates qd (default 0): the
    platform's slides from the project's forward kinematics and Jacobian."""
    qd = np.zeros(3) if qd is None else qd
    x0 = robot.forward_kinematics(np.zeros(3))
    d.qpos[:3] = q
    d.qpos[3:] = robot.forward_kinematics(q) - x0
    d.qvel[:3] = qd
    d.qvel[3:] = robot.jacobian(q) @ qd


def run_pd(robot, xml, q_ref, qd_ref, q0, steps_per_period=1, integrator=None):
    """The paper's PD at 1 kHz on MuJoCo; the joint angles at each period."""
    m, d = load(xml, 1e-3 / steps_per_period, integrator)
    place(robot, d, q0)
    mujoco.mj_forward(m, d)
    q = np.empty_like(q_ref)
    for k in range(len(q_ref)):
        q[k] = d.qpos[:3]
        d.ctrl[:] = KP * (q_ref[k] - d.qpos[:3]) + KD * (qd_ref[k] - d.qvel[:3])
        mujoco.mj_step(m, d, nstep=steps_per_period)
    return q, m, d


def rmse(q, q_ref):
    return np.sqrt(((q - q_ref) ** 2).mean(axis=0))


def test_model_compiles_in_its_reference_pose_with_every_forearm_at_length():
    robot = slit2fnn.DeltaRobot()
    m, d = load(robot.to_mjcf(payload=2.0))
    mujoco.mj_forward(m, d)
    assert (m.nq, m.nv, m.nu, m.neq) == (6, 6, 3, 3)
    np.testing.assert_allclose(d.ten_length, robot.to_dict()["forearm_length_m"], rtol=0, atol=1e-12)
    # The mass: arms + platform + payload (MuJoCo's total body mass).
    p = robot.to_dict()
    elbow = p["elbow_mass_kg"] + p["forearm_elbow_share"] * p["forearm_mass_kg"]
    platform = p["platform_mass_kg"] + 3 * (1 - p["forearm_elbow_share"]) * p["forearm_mass_kg"]
    assert m.body_mass.sum() == pytest.approx(3 * (p["arm_mass_kg"] + elbow) + platform + 2.0, rel=1e-9)
    # The keyframe is the paper's home.
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    np.testing.assert_allclose(d.site("tcp").xpos, [0.0, 0.0, -0.6769], atol=1e-12)
    np.testing.assert_allclose(d.ten_length, p["forearm_length_m"], atol=1e-12)


def rk4(robot, q, qd, tau, payload, h, n):
    """The project's forward dynamics integrated with RK4 (n steps of h s)."""

    def f(q, qd):
        return robot.forward_dynamics(q, qd, tau, payload=payload)

    for _ in range(n):
        k1v, k1a = qd, f(q, qd)
        k2v = qd + 0.5 * h * k1a
        k2a = f(q + 0.5 * h * k1v, k2v)
        k3v = qd + 0.5 * h * k2a
        k3a = f(q + 0.5 * h * k2v, k3v)
        k4v = qd + h * k3a
        k4a = f(q + h * k3v, k4v)
        q, qd = q + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v), qd + h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a)
    return q


@pytest.mark.parametrize("payload", [0.0, 2.0])
def test_dynamics_agree_with_mujoco_at_random_states(payload):
    # Coulomb friction off on both sides (MuJoCo's is a constraint, the
    # project's a smoothed sign): what remains is the mass matrix, Coriolis,
    # gravity, viscous friction and the closed chain.
    robot = slit2fnn.DeltaRobot(coulomb_friction_nm=0.0)
    m, d = load(robot.to_mjcf(payload=payload))
    home = robot.inverse_kinematics([0.0, 0.0, -0.6769])
    rng = np.random.default_rng(1)
    at_rest, moving = 0.0, 0.0
    for _ in range(20):
        q = home + rng.uniform(-0.3, 0.3, 3)
        qd = rng.uniform(-3.0, 3.0, 3)
        tau = rng.uniform(-20.0, 20.0, 3)
        # At rest, the accelerations (mass matrix, gravity, the chain).
        place(robot, d, q)
        d.ctrl[:] = tau
        mujoco.mj_forward(m, d)
        ours = robot.forward_dynamics(q, np.zeros(3), tau, payload=payload)
        at_rest = max(at_rest, np.abs(d.qacc[:3] - ours).max() / np.abs(ours).max())
        # Moving, 20 ms of motion under the torque: MuJoCo's constraint
        # leaves out the J-dot q-dot term and corrects the drift through
        # solref, so its accelerations of a moving robot differ by about 1 %
        # while its motion follows the exact chain.
        place(robot, d, q, qd)
        mujoco.mj_step(m, d, nstep=20)
        ours = rk4(robot, q, qd, tau, payload, 1e-4, 200)
        moving = max(moving, np.abs(d.qpos[:3] - ours).max() / np.abs(ours - q).max())
    # MuJoCo's constraints are soft (impedance 0.9999): 1e-4 of the
    # constraint force is missing (measured: about 1e-4 at rest, 4e-4 moving).
    assert at_rest < 1e-3, at_rest
    assert moving < 2e-3, moving


def test_sim1_pd_agrees_with_mujoco_and_reports_the_speed_ratio(capsys):
    robot = slit2fnn.DeltaRobot()
    ours = slit2fnn.sim1("pd")
    q, q_ref, qd_ref = (np.asarray(ours[k]) for k in ("q", "q_ref", "qd_ref"))
    xml = robot.to_mjcf()
    q_mj, m, d = run_pd(robot, xml, q_ref, qd_ref, q[0])
    ref = np.asarray(ours["rmse_joint_rad"])
    np.testing.assert_allclose(rmse(q, q_ref), ref, rtol=1e-12)
    rel = np.abs(rmse(q_mj, q_ref) / ref - 1)
    assert rel.max() < 0.01, rel
    # The forearms stayed at their length throughout.
    assert np.abs(d.ten_length - robot.to_dict()["forearm_length_m"]).max() < 1e-6

    # Time per control period, in one process: MuJoCo's mj_step (1 ms, the
    # export's RK4, and MuJoCo's default-style implicitfast) against the
    # project's whole control step (controller, RK4, metrics) as the run
    # measures it. Reported, never asserted (docs/PERFORMANCE.md). Rounds in
    # turns, so that a busy minute of the shared machine slows both sides;
    # the best of each side over the rounds.
    sims = {name: load(xml, 1e-3, name) for name in ("RK4", "IMPLICITFAST")}

    def mj_us(integrator):
        m, d = sims[integrator]
        mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
        n = 4000
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=n)
        return (time.perf_counter() - t0) / n * 1e6

    # Both sides on one CPU: the project's run steps on a worker thread
    # (the GIL released, Ctrl-C watched), which the system may place on
    # another CPU than MuJoCo's; on the 2-vCPU test machine that put the
    # ratio at 17-19x in some runs of the whole suite, 25x pinned
    # (docs/PERFORMANCE.md, "MuJoCo"). A thread inherits the mask.
    pinned = hasattr(os, "sched_setaffinity")
    if pinned:
        mask = os.sched_getaffinity(0)
        os.sched_setaffinity(0, {min(mask)})
    try:
        rounds = [
            (mj_us("RK4"), slit2fnn.sim1("pd")["wall_time_s"] / len(q) * 1e6, mj_us("IMPLICITFAST")) for _ in range(7)
        ]
        slit_us = min(slit2fnn.sim1()["wall_time_s"] for _ in range(3)) / len(q) * 1e6
    finally:
        if pinned:
            os.sched_setaffinity(0, mask)
    rk4, ours_us, fast = (min(r[i] for r in rounds) for i in range(3))
    pairs = np.median([r[0] / r[1] for r in rounds])
    with capsys.disabled():
        print(
            f"\n[mujoco] sim 1 PD joint RMSE rel. difference {rel.max():.1e}; per 1 ms period, best of 7 rounds in turns"
            f"{' on one CPU' if pinned else ''}: "
            f"MuJoCo mj_step RK4 {rk4:.2f} us, implicitfast {fast:.2f} us; project PD {ours_us:.2f} us, "
            f"SLIT2FNN {slit_us:.2f} us; ratio (MuJoCo RK4 / project PD) {rk4 / ours_us:.1f}x "
            f"(median of the rounds' ratios {pairs:.1f}x), (implicitfast / project PD) {fast / ours_us:.1f}x"
        )


def test_the_docs_loop_drives_the_mujoco_model_as_slit2fnn_drives_the_project_robot():
    # docs/MUJOCO.md's loop, run as written: three Slit2fnn joints on
    # MuJoCo through sim 1.
    doc = (Path(__file__).resolve().parents[3] / "docs" / "MUJOCO.md").read_text()
    code = re.search(r"```python\n(.*?)```", doc, re.S).group(1)
    scope = {}
    exec(compile(code, "docs/MUJOCO.md", "exec"), scope)
    errors = np.array(scope["errors"])
    ours = slit2fnn.sim1()
    rel = np.abs(np.sqrt((errors**2).mean(axis=0)) / np.asarray(ours["rmse_joint_rad"]) - 1)
    assert len(errors) == len(ours["t"]) and rel.max() < 0.01, rel
    # ... and it learned: far below PD's error on the same model.
    assert (np.sqrt((errors**2).mean(axis=0)) < 0.5 * np.asarray(slit2fnn.sim1("pd")["rmse_joint_rad"])).all()


@pytest.mark.skipif(not os.environ.get("DELTA_CLI"), reason="DELTA_CLI names the delta-cli binary")
def test_cli_export_writes_the_same_model(tmp_path):
    out = tmp_path / "robot.xml"
    subprocess.run([os.environ["DELTA_CLI"], "export", "--mjcf", str(out), "--payload", "2kg"], check=True)
    assert out.read_text() == slit2fnn.DeltaRobot().to_mjcf(payload=2.0)
    mujoco.MjModel.from_xml_path(str(out))
