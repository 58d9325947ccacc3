"""What a user waits for, against the core run: sims 1 and 3 with SLIT2FNN.

In rounds, in turns, each side on the same CPU:

- core: the run of a validated description with no sink (``perf_probe
  run-simN``) and the validation alone (``perf_probe validate-simN``), the
  two halves of what ``delta-cli run`` and ``slit2fnn.simulate`` do;
- ``delta-cli run --preset simN``: the ``wall_time_s`` it reports (the run
  alone, as it should be: its validation is before the clock starts);
- ``slit2fnn.simulate(preset="simN")`` with its arrays: the wall time of the
  call, as a user waits for it.

Each side measures in a process of its own, started fresh each round (a
process that has forked pays copy-on-write faults on its heap afterwards,
which would burden whichever side ran in the parent).

Prints the medians and, per round, the ratios python / (core run +
validation) and delta-cli's wall_time_s / core run; the table gives the
median ratio of the rounds and its range. A benchmark, not a test: run it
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


def probe(work: str, n: int) -> float:
    """Milliseconds an iteration of perf_probe's `work`."""
    out = subprocess.run([str(RELEASE / "perf_probe"), work, str(n)], check=True, capture_output=True, text=True)
    return float(out.stdout.split()[0]) / 1e6


def cli_wall(preset: str, n: int, tmp: str) -> float:
    """The median wall_time_s (ms) `delta-cli run` reports over n runs."""
    summary = os.path.join(tmp, "s.json")
    walls = []
    for _ in range(n):
        if os.path.exists(summary):
            os.remove(summary)
        subprocess.run(
            [str(RELEASE / "delta-cli"), "run", "--preset", preset, "--summary", summary],
            check=True,
            capture_output=True,
        )
        with open(summary, encoding="utf-8") as f:
            walls.append(json.load(f)["wall_time_s"] * 1e3)
    return statistics.median(walls)


#: The Python side, in a process of its own as the probe's: n calls after
#: one to load the module's lazy parts, the median printed in ms.
PYTHON_SIDE = """
import statistics, sys, time
import slit2fnn
preset, n = sys.argv[1], int(sys.argv[2])
slit2fnn.simulate(preset=preset, duration=0.1)
times = []
for _ in range(n):
    t0 = time.perf_counter()
    r = slit2fnn.simulate(preset=preset)
    times.append((time.perf_counter() - t0) * 1e3)
    assert r["q"].shape[0] > 0
print(statistics.median(times))
"""


def python_call(preset: str, n: int) -> float:
    """The median wall time (ms) of `slit2fnn.simulate(preset=...)` over n
    calls, in a fresh process (as each side is: none measures in a process
    that forked the others)."""
    out = subprocess.run(
        [sys.executable, "-c", PYTHON_SIDE, preset, str(n)], check=True, capture_output=True, text=True
    )
    return float(out.stdout.split()[-1])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--rounds", type=int, default=9)
    p.add_argument("--per-round", type=int, default=5)
    a = p.parse_args()
    cpu = sorted(os.sched_getaffinity(0))[-1]
    os.sched_setaffinity(0, {cpu})  # the processes it starts run there
    with tempfile.TemporaryDirectory() as tmp:
        for preset in ("sim1", "sim3"):
            rows: dict[str, list[float]] = {"run": [], "validate": [], "cli": [], "python": []}
            py_ratio, cli_ratio = [], []
            for k in range(a.rounds):
                sides = [
                    ("run", lambda preset=preset: probe(f"run-{preset}", a.per_round)),
                    ("validate", lambda preset=preset: probe(f"validate-{preset}", a.per_round)),
                    ("cli", lambda preset=preset: cli_wall(preset, a.per_round, tmp)),
                    ("python", lambda preset=preset: python_call(preset, a.per_round)),
                ]
                if k % 2:
                    sides.reverse()
                got = {name: f() for name, f in sides}
                for name, v in got.items():
                    rows[name].append(v)
                py_ratio.append(got["python"] / (got["run"] + got["validate"]))
                cli_ratio.append(got["cli"] / got["run"])
            med = {k: statistics.median(v) for k, v in rows.items()}
            print(
                f"{preset}: core run {med['run']:.2f} ms, validation {med['validate']:.2f} ms, "
                f"delta-cli wall_time_s {med['cli']:.2f} ms, slit2fnn.simulate {med['python']:.2f} ms "
                f"(medians of {a.rounds} rounds of {a.per_round}, CPU {cpu})"
            )
            print(
                f"  simulate / (run + validation): {statistics.median(py_ratio):.3f} "
                f"({min(py_ratio):.3f}-{max(py_ratio):.3f}); "
                f"delta-cli wall_time_s / run: {statistics.median(cli_ratio):.3f} "
                f"({min(cli_ratio):.3f}-{max(cli_ratio):.3f})"
            )


if __name__ == "__main__":
    main()
