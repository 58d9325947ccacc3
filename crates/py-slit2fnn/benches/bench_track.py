"""Your own robot's closed loop against MuJoCo alone: ``slit2fnn.mujoco.track``
with SLIT2FNN on all 7 joints of gymnasium's pusher against a bare
``mj_step`` loop over the same steps (rounds alternated, medians of the
ratios), and ``slit2fnn.Joints.step`` per call and per joint. A benchmark,
not a test::

    .venv/bin/python crates/py-slit2fnn/benches/bench_track.py
"""

import os
import statistics
import tempfile
import time

import gymnasium
import mujoco
import numpy as np
import slit2fnn
import slit2fnn.mujoco as smj

PUSHER = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets", "pusher.xml")
STEPS = 3000  # 30 s at the model's 10 ms


def bare(m, start, ctrl):
    """A bare Python loop of mj_step over the same steps: from the run's
    start, each period's commands as the run sent them (the same states,
    so the same contacts and solver work), and nothing else."""
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = start
    mujoco.mj_forward(m, d)
    rows = [np.array(c) for c in ctrl]
    t0 = time.perf_counter()
    for c in rows:
        d.ctrl[:] = c
        mujoco.mj_step(m, d)
    return time.perf_counter() - t0


def bare_c(m, steps):
    """mj_step's own loop in C (nstep) at rest: MuJoCo with nothing around it."""
    d = mujoco.MjData(m)
    t0 = time.perf_counter()
    mujoco.mj_step(m, d, nstep=steps)
    return time.perf_counter() - t0


def main(rounds=7):
    m = mujoco.MjModel.from_xml_path(PUSHER)
    ref = smj.Sines(m, 0.2, 2.0)
    duration = STEPS * m.opt.timestep
    # track's control loop as it times itself (its preparation: the
    # reference sampled, the defaults' inverse dynamics, the result).
    first = smj.track(m, ref, "slit2fnn", duration=duration)
    start = (np.array(m.qpos0), np.zeros(m.nv))
    start[0][smj.Plant(m).qpos] = first["q_ref"][0]
    start[1][smj.Plant(m).dof] = first["qd_ref"][0]
    rows = []
    for _ in range(rounds):
        t_bare = bare(m, start, first["ctrl"])
        t_c = bare_c(m, STEPS)
        r = smj.track(m, ref, "slit2fnn", duration=duration)
        rows.append((t_bare, t_c, r["wall_time_s"], r["loop_wall_time_s"]))
    b, c, tr, loop = (statistics.median(x[i] for x in rows) for i in range(4))
    ratio = statistics.median(x[3] / x[0] for x in rows)
    ratio_c = statistics.median(x[3] / x[1] for x in rows)
    whole = statistics.median(x[2] / x[0] for x in rows)
    us = 1e6 / STEPS
    print(
        f"pusher, {STEPS} steps, medians of {rounds} alternated rounds: bare Python mj_step loop on the run's "
        f"commands {b * us:.2f} us/step, mj_step(nstep) at rest {c * us:.2f} us/step; track with SLIT2FNN on 7 joints {tr * us:.2f} us/step, "
        f"its control loop {loop * us:.2f} us/step (the rest: the reference, the defaults, the result); "
        f"the loop / bare Python loop "
        f"{ratio:.2f}x, / mj_step(nstep) {ratio_c:.2f}x; the whole call / bare loop {whole:.2f}x; "
        f"RMSE {1e3 * r['rmse_mean_rad']:.2f} mrad"
    )
    # The MCAP log (mcap=): the whole call logged against the same call
    # unlogged, in turns, uncompressed and zstd.
    with tempfile.TemporaryDirectory() as tmp:
        logs = {c: os.path.join(tmp, f"{c}.mcap") for c in ("none", "zstd")}
        turns = []
        for _ in range(rounds):
            row = [smj.track(m, ref, "slit2fnn", duration=duration)["wall_time_s"]]
            for c, path in logs.items():
                t0 = time.perf_counter()
                smj.track(m, ref, "slit2fnn", duration=duration, mcap=path, log_compression=c)
                row.append(time.perf_counter() - t0)
            turns.append(row)
        sizes = {c: os.path.getsize(p) / 1e6 for c, p in logs.items()}
    plain = statistics.median(x[0] for x in turns)
    print(
        f"track with mcap= ({STEPS} steps, medians of {rounds} rounds in turns): unlogged {plain:.3f} s; "
        + "; ".join(
            f"{c} {statistics.median(x[i + 1] for x in turns):.3f} s "
            f"({statistics.median(x[i + 1] / x[0] for x in turns):.1f}x, {sizes[c]:.1f} MB)"
            for i, c in enumerate(logs)
        )
    )
    for n in (1, 3, 7, 16):
        j = slit2fnn.Joints(n)
        e, de = np.full(n, 0.01), np.zeros(n)
        calls = 20000
        best = []
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(calls):
                j.step(e, de, 1e-3)
            best.append((time.perf_counter() - t0) / calls)
        print(f"Joints({n}).step: {1e6 * min(best):.3f} us a call (best of 5), {1e9 * min(best) / n:.0f} ns a joint")


if __name__ == "__main__":
    main()
