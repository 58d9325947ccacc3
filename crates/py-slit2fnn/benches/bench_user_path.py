"""What a user waits for, against the core run: sims 1 and 3 with SLIT2FNN.

In rounds, in turns, each side on the same CPU:

- core: the run of a validated description with no sink (``perf_probe
  sim1`` / ``sim3-run``) and the validation alone (``perf_probe validate-simN``), the
  two halves of what ``delta-cli run`` and ``slit2fnn.simulate`` do;
- ``delta-cli run --preset simN``: the ``wall_time_s`` it reports (the run
  alone, as it should be: its validation is before the clock starts);
- ``slit2fnn.simulate(preset="simN")`` with its arrays: the wall time of the
  call, as a user waits for it.

Each side measures in a process of its own, started fresh each round (a
process that has forked pays copy-on-write faults on its heap afterwards,
which would burden whichever side ran in the parent).

Prints the medians and, per round, the ratios python / (core run +
validation) (for a process's first call too, which grows the heap for its
arrays) and delta-cli's wall_time_s / core run, each as the median ratio
of the rounds and its range. A benchmark, not a test: run it
by hand (``docs/PERFORMANCE.md``)::

    cargo build --release -p delta-cli -p slit2fnn-tools
    .venv/bin/python crates/py-slit2fnn/benches/bench_user_path.py [--rounds 9]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
RELEASE = ROOT / "target" / "release"
#: perf_probe's workload for the run alone of each preset.
RUN = {"sim1": "sim1", "sim3": "sim3-run"}


def probe(work: str, n: int) -> float:
    """Milliseconds an iteration of perf_probe's `work`."""
    out = subprocess.run([str(RELEASE / "perf_probe"), work, str(n)], check=True, capture_output=True, text=True)
    return float(out.stdout.split()[0]) / 1e6


def cli_wall(preset: str, n: int, tmp: str) -> float:
    """The median wall_time_s (ms) `delta-cli run` reports over n runs."""
    summary = os.path.join(tmp, "s.json")
    walls: list[float] = []
    for _ in range(n):
        if os.path.exists(summary):
            os.remove(summary)
        subprocess.run(
            [str(RELEASE / "delta-cli"), "run", "--preset", preset, "--summary", summary],
            check=True,
            capture_output=True,
        )
        with open(summary, encoding="utf-8") as f:
            walls.append(float(json.load(f)["wall_time_s"]) * 1e3)
    return statistics.median(walls)


#: The Python side, in a process of its own as the probe's: the first call
#: of the process timed alone, then n calls after four more (a process's
#: first calls grow its heap for the arrays: page faults a later call does
#: not pay), their median; both in ms.
PYTHON_SIDE = """
import statistics, sys, time
import slit2fnn
preset, n = sys.argv[1], int(sys.argv[2])
t0 = time.perf_counter()
slit2fnn.simulate(preset=preset)
first = (time.perf_counter() - t0) * 1e3
for _ in range(4):
    slit2fnn.simulate(preset=preset)
times = []
for _ in range(n):
    t0 = time.perf_counter()
    r = slit2fnn.simulate(preset=preset)
    times.append((time.perf_counter() - t0) * 1e3)
    assert r["q"].shape[0] > 0
print(first, statistics.median(times))
"""


def python_call(preset: str, n: int) -> tuple[float, float]:
    """The wall times (ms) of `slit2fnn.simulate(preset=...)`: a process's
    first call, and the median of n later calls, in a fresh process (as
    each side is: none measures in a process that forked the others)."""
    out = subprocess.run(
        [sys.executable, "-c", PYTHON_SIDE, preset, str(n)], check=True, capture_output=True, text=True
    )
    first, later = out.stdout.split()[-2:]
    return float(first), float(later)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rounds", type=int, default=9)
    p.add_argument("--per-round", type=int, default=5)
    a = p.parse_args()
    cpu = sorted(os.sched_getaffinity(0))[-1]
    os.sched_setaffinity(0, {cpu})  # the processes it starts run there
    with tempfile.TemporaryDirectory() as tmp:
        for preset in ("sim1", "sim3"):
            rows: dict[str, list[float]] = {"run": [], "validate": [], "cli": [], "python": [], "first": []}
            py_ratio, first_ratio, cli_ratio = [], [], []
            for k in range(a.rounds):
                order = ["run", "validate", "cli", "python"]
                if k % 2:
                    order.reverse()
                got: dict[str, float] = {}
                for name in order:
                    if name == "python":
                        got["first"], got["python"] = python_call(preset, a.per_round)
                    elif name == "cli":
                        got["cli"] = cli_wall(preset, a.per_round, tmp)
                    else:
                        got[name] = probe(RUN[preset] if name == "run" else f"validate-{preset}", a.per_round)
                for name, x in got.items():
                    rows[name].append(x)
                core = got["run"] + got["validate"]
                py_ratio.append(got["python"] / core)
                first_ratio.append(got["first"] / core)
                cli_ratio.append(got["cli"] / got["run"])
            med = {k: statistics.median(v) for k, v in rows.items()}

            def band(r: list[float]) -> str:
                return f"{statistics.median(r):.3f} ({min(r):.3f}-{max(r):.3f})"

            print(
                f"{preset}: core run {med['run']:.2f} ms, validation {med['validate']:.2f} ms, "
                f"delta-cli wall_time_s {med['cli']:.2f} ms, slit2fnn.simulate {med['python']:.2f} ms "
                f"(a process's first call {med['first']:.2f} ms; medians of {a.rounds} rounds of "
                f"{a.per_round}, CPU {cpu})"
            )
            print(
                f"  simulate / (run + validation): {band(py_ratio)}; the first call's: {band(first_ratio)}; "
                f"delta-cli wall_time_s / run: {band(cli_ratio)}"
            )


if __name__ == "__main__":
    main()
