"""The cost of Python in the loop: a trivial Python controller against the
built-in PD on sim 1 (the callback's overhead per control step), and
``env.step`` of the Gymnasium environment. A benchmark, not a test::

    .venv/bin/python crates/py-slit2fnn/benches/bench_user_code.py
"""

import statistics
import time

import numpy as np
import slit2fnn
import slit2fnn.envs as sgym

ZERO = (0.0, 0.0, 0.0)


def trivial(t, q, qd, q_ref, qd_ref, qdd_ref):
    return ZERO


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def main(repeat=7):
    builtin, python = [], []
    for _ in range(repeat):  # alternated, medians
        builtin.append(timed(lambda: slit2fnn.simulate(preset="sim1", controller="pd")))
        python.append(timed(lambda: slit2fnn.simulate(preset="sim1", controller=trivial)))
    b, p = statistics.median(builtin), statistics.median(python)
    print(
        f"sim 1 (8000 steps): built-in PD {1e3 * b:.1f} ms, trivial Python controller {1e3 * p:.1f} ms: "
        f"{1e6 * (p - b) / 8000:.2f} us per step for the callback"
    )
    for label, env in [
        ("unwrapped", sgym.DeltaTrackingEnv(preset="sim1", residual="pd")),
        (
            "gymnasium.make (with its checking wrappers)",
            __import__("gymnasium").make(sgym.ENV_ID, preset="sim1", residual="pd"),
        ),
    ]:
        per = []
        for _ in range(3):
            env.reset(seed=1)
            a, n, t0 = np.zeros(3), 0, time.perf_counter()
            while True:
                _, _, terminated, truncated, _ = env.step(a)
                n += 1
                if terminated or truncated:
                    break
            per.append((time.perf_counter() - t0) / n)
        print(f"env.step, {label}: {1e6 * statistics.median(per):.2f} us")


if __name__ == "__main__":
    main()
