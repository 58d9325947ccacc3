"""Sweep throughput: a 2,000-run sim-1 Monte Carlo on a local Dask cluster
(2 worker processes), on threads, and with ``delta-cli sweep``, alternated
in one run; and the cost of one task, for the cost model of docs/CLUSTER.md.

A benchmark, not a test. From the repository root, with the release wheel in
the test venv and the release CLI built::

    cargo build --release -p delta-cli
    .venv/bin/python crates/py-slit2fnn/benches/bench_sweep.py
"""

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import slit2fnn

ROOT = Path(__file__).resolve().parents[3]
CLI = os.environ.get("DELTA_CLI") or str(ROOT / "target" / "release" / "delta-cli")
REPEAT = int(os.environ.get("REPEAT", "3"))

# 2 controllers x 1000 draws of the paper's sim 1 (8 s at 1 kHz each).
PLAN = dict(
    preset="sim1", controllers="pd,slit2fnn", monte_carlo=1000, seed=3, payloads="0..5", friction_scale="0.5..2"
)
CLI_ARGS = [
    "sweep",
    "--preset",
    "sim1",
    "--controllers",
    "pd,slit2fnn",
    "--monte-carlo",
    "1000",
    "--seed",
    "3",
    "--payloads",
    "0..5",
    "--friction-scale",
    "0.5..2",
]
RUNS = 2000


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def main():
    from distributed import Client, LocalCluster

    tmp = Path(tempfile.mkdtemp())
    t0 = time.perf_counter()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    client = Client(cluster)
    startup = time.perf_counter() - t0
    # Warm the workers (import, first run) outside the timings.
    slit2fnn.sweep(client=client, **dict(PLAN, monte_carlo=4))
    times = {
        "delta-cli sweep (rayon, 2 threads)": [],
        "slit2fnn.sweep, LocalCluster(2)": [],
        "slit2fnn.sweep, 2 threads": [],
    }
    for k in range(REPEAT):
        times["delta-cli sweep (rayon, 2 threads)"].append(
            timed(
                lambda k=k: subprocess.run(
                    [CLI, *CLI_ARGS, "--out", str(tmp / f"cli{k}.csv")], check=True, capture_output=True
                )
            )
        )
        times["slit2fnn.sweep, LocalCluster(2)"].append(
            timed(lambda k=k: slit2fnn.sweep(client=client, out=tmp / f"dask{k}.csv", **PLAN))
        )
        times["slit2fnn.sweep, 2 threads"].append(
            timed(lambda k=k: slit2fnn.sweep(threads=2, out=tmp / f"threads{k}.csv", **PLAN))
        )
    cli = statistics.median(times["delta-cli sweep (rayon, 2 threads)"])
    print(f"{RUNS} runs of sim 1, {REPEAT} repetitions alternated; LocalCluster start {startup:.1f} s (not counted)\n")
    print("| engine | median s | runs/s | vs delta-cli |")
    print("|---|---|---|---|")
    for name, v in times.items():
        m = statistics.median(v)
        print(f"| {name} | {m:.2f} | {RUNS / m:.0f} | {cli / m:.2f} |")

    # The cost of a task: 256 runs of 1 ms each (one control step) as 256
    # tasks and as 4 tasks; the difference per extra task is the overhead.
    tiny = dict(preset="sim1", duration=0.001, monte_carlo=256, payloads="0..5")
    one = statistics.median(timed(lambda: slit2fnn.sweep(client=client, batch_size=1, **tiny)) for _ in range(3))
    many = statistics.median(timed(lambda: slit2fnn.sweep(client=client, batch_size=64, **tiny)) for _ in range(3))
    per_task = (one - many) / (256 - 4)
    per_run = statistics.median(times["slit2fnn.sweep, LocalCluster(2)"]) * 2 / RUNS
    print(
        f"\nper-task overhead (scheduling, transfer, writing): {1e3 * per_task:.2f} ms; "
        f"per-run cost on one worker core: {1e3 * per_run:.1f} ms (sim 1, 8 s)"
    )
    client.close()
    cluster.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
