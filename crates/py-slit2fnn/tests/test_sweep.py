"""Sweeps on threads and on a local Dask cluster: the same rows as
``delta-cli sweep`` for the same arguments, bit for bit; no row lost or
doubled when a worker dies; failures are rows; a killed sweep resumes."""

import csv
import importlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import slit2fnn

# The module (also the package's `sweep` attribute, callable as the function).
sweep_module = importlib.import_module("slit2fnn.sweep")

ROOT = Path(__file__).resolve().parents[3]

# A small Monte Carlo: 2 controllers x 12 draws of sim 1 shortened to 1 s.
PLAN = dict(
    preset="sim1",
    duration=1.0,
    controllers="pd,slit2fnn",
    monte_carlo=12,
    seed=5,
    payloads="0..5",
    friction_scale="0.5..2",
    noise_std="0..1e-4",
)
CLI_ARGS = [
    "--preset",
    "sim1",
    "--duration",
    "1s",
    "--controllers",
    "pd,slit2fnn",
    "--monte-carlo",
    "12",
    "--seed",
    "5",
    "--payloads",
    "0..5",
    "--friction-scale",
    "0.5..2",
    "--noise-std",
    "0..1e-4",
]


def cli():
    exe = os.environ.get("DELTA_CLI") or str(ROOT / "target" / "debug" / "delta-cli")
    if not Path(exe).exists():
        pytest.fail(f"the delta-cli binary is needed at {exe} (cargo build -p delta-cli, or set DELTA_CLI)")
    return exe


def cli_rows(tmp_path):
    out = tmp_path / "cli.csv"
    subprocess.run([cli(), "sweep", *CLI_ARGS, "--out", str(out)], check=True, capture_output=True)
    with open(out, newline="") as f:
        rows = [sweep_module._parse_csv_row(r) for r in csv.DictReader(f)]
    return sorted(rows, key=lambda r: r["run"])


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c,
        distributed.Client(c) as client,
    ):
        yield client


def test_local_rows_equal_the_cli_rows_bit_for_bit(tmp_path):
    rows = slit2fnn.sweep(**PLAN)
    assert [r["run"] for r in rows] == list(range(24))
    assert rows == cli_rows(tmp_path)
    assert all(r["error"] is None for r in rows)
    # The columns are the CLI's, in its order.
    with open(tmp_path / "cli.csv") as f:
        assert tuple(f.readline().strip().split(",")) == slit2fnn.SWEEP_FIELDS
    # And one row equals the run made alone.
    spec = slit2fnn.sweep_specs(slit2fnn.sweep_plan(**PLAN), [13])[0]["spec"]
    alone = slit2fnn.simulate(spec)
    assert rows[13]["rmse_joint1_rad"] == alone["rmse_joint_rad"][0]
    assert rows[13]["seed"] == spec["seed"] == 5 + 1


def test_cluster_rows_equal_the_local_rows(cluster, tmp_path):
    rows = slit2fnn.sweep(client=cluster, batch_size=5, out=tmp_path / "rows.jsonl", **PLAN)
    assert rows == slit2fnn.sweep(**PLAN)
    written = [json.loads(line) for line in (tmp_path / "rows.jsonl").read_text().splitlines()]
    assert sorted(written, key=lambda r: r["run"]) == rows
    # The same plan again, straight after: each sweep keeps its own copy of
    # the plan on the workers (a shared one was released under the second).
    for _ in range(3):
        assert slit2fnn.sweep(client=cluster, batch_size=1, **dict(PLAN, duration=0.01)) == slit2fnn.sweep(
            **dict(PLAN, duration=0.01)
        )


def test_a_killed_worker_loses_and_doubles_no_row(cluster, tmp_path):
    plan = dict(PLAN, monte_carlo=60)
    want = slit2fnn.sweep(**plan)
    killed = []

    def kill_one(done, total):
        if not killed:
            pid = next(iter(cluster.run(os.getpid).values()))
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    out = tmp_path / "rows.csv"
    rows = slit2fnn.sweep(client=cluster, batch_size=4, out=out, progress=kill_one, **plan)
    assert killed
    assert rows == want
    with open(out, newline="") as f:
        ids = [int(r["run"]) for r in csv.DictReader(f)]
    assert sorted(ids) == list(range(120)), "every run written exactly once"
    cluster.wait_for_workers(2, timeout=60)


def test_a_failing_run_is_a_row_with_its_error_and_the_sweep_finishes(tmp_path):
    good = slit2fnn.run_spec(preset="sim1", duration=0.5)
    bad = dict(good, duration_s=-1.0)
    rows = slit2fnn.sweep([good, bad, good, {"no_such_key": 1}], threads=2, out=tmp_path / "r.csv")
    assert [r["error"] is None for r in rows] == [True, False, True, False]
    assert "duration_s" in rows[1]["error"] and "no_such_key" in rows[3]["error"]
    assert rows[0]["rmse_joint1_rad"] == rows[2]["rmse_joint1_rad"]


def test_one_run_description_is_a_sweep_of_one_run():
    spec = slit2fnn.run_spec(preset="sim1", duration=0.2)
    one, listed = slit2fnn.sweep(spec), slit2fnn.sweep([spec])
    assert len(one) == 1 and one[0]["error"] is None
    assert one == listed


def test_an_interrupted_sweep_resumes_to_exactly_the_full_set(tmp_path):
    want = slit2fnn.sweep(**PLAN)
    out = tmp_path / "rows.csv"
    calls = []

    def crash(done, total):
        calls.append(done)
        if len(calls) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        slit2fnn.sweep(out=out, batch_size=3, threads=1, progress=crash, **PLAN)
    partial = out.read_text().splitlines()
    assert 1 + 6 <= len(partial) < 1 + 24, "the finished batches are on disk"
    # A crash in the middle of a line is repaired too.
    with open(out, "a") as f:
        f.write("99,pd,1.0")
    seen = []
    rows = slit2fnn.sweep(out=out, batch_size=3, progress=lambda d, t: seen.append(d), **PLAN)
    assert rows == want
    assert seen[0] > 6, "the rows already written were skipped"
    with open(out, newline="") as f:
        ids = sorted(int(r["run"]) for r in csv.DictReader(f))
    assert ids == list(range(24))
    # Another sweep into the same file is refused.
    with pytest.raises(ValueError, match="another sweep"):
        slit2fnn.sweep(out=out, **dict(PLAN, seed=6))


def test_emitted_specs_run_to_the_same_rows(tmp_path):
    specs = tmp_path / "runs.jsonl"
    subprocess.run([cli(), "sweep", *CLI_ARGS, "--emit-specs", str(specs)], check=True, capture_output=True)
    lines = [json.loads(line) for line in specs.read_text().splitlines()]
    assert [x["run"] for x in lines] == list(range(24))
    plan_runs = slit2fnn.sweep_specs(slit2fnn.sweep_plan(**PLAN))
    assert [x["spec"] for x in lines] == [x["spec"] for x in plan_runs]
    rows = slit2fnn.sweep(specs)
    want = slit2fnn.sweep(**PLAN)
    for a, b in zip(rows, want):
        assert {k: a[k] for k in a if k.startswith("rmse")} == {k: b[k] for k in b if k.startswith("rmse")}


def test_one_log_per_run(tmp_path):
    rows = slit2fnn.sweep(**dict(PLAN, monte_carlo=2), mcap_dir=tmp_path / "logs")
    names = sorted(p.name for p in (tmp_path / "logs").iterdir())
    assert names == [f"run-{i:06d}.mcap" for i in range(4)] and len(rows) == 4


def test_the_command_line(tmp_path):
    out = tmp_path / "rows.jsonl"
    args = [
        sys.executable,
        "-m",
        "slit2fnn.sweep",
        "--out",
        str(out),
        "--preset",
        "sim1",
        "--duration",
        "1",
        "--controllers",
        "pd,slit2fnn",
        "--monte-carlo",
        "12",
        "--seed",
        "5",
        "--payloads",
        "0..5",
        "--friction-scale",
        "0.5..2",
        "--noise-std",
        "0..1e-4",
    ]
    r = subprocess.run(args, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "24 runs (0 failed)" in r.stdout
    rows = sorted((json.loads(line) for line in out.read_text().splitlines()), key=lambda x: x["run"])
    assert rows == slit2fnn.sweep(**PLAN)
    bad = subprocess.run([*args[:5], "--preset", "sim1", "--payloads", "x"], capture_output=True, text=True)
    assert bad.returncode == 2 and "payloads" in bad.stderr and "Traceback" not in bad.stderr


def test_bad_sweeps_are_clear_errors():
    with pytest.raises(ValueError, match="`payloads`.*monte_carlo=N"):
        slit2fnn.sweep_plan(preset="sim1", payloads="0..5")
    with pytest.raises(ValueError, match="1e8"):
        slit2fnn.sweep_plan(preset="sim1", monte_carlo=10**9)
    with pytest.raises(ValueError, match="monte_carlo"):
        slit2fnn.sweep_plan(preset="sim1", monte_carlo=0, payloads="0..5")
    with pytest.raises(TypeError, match="out"):
        slit2fnn.sweep_plan(preset="sim1", mcap="x.mcap")
    with pytest.raises(ValueError, match="unknown controller"):
        slit2fnn.sweep_plan(controllers="pd,lqr")
    # An axis value its runs would refuse, before any run, naming the keyword.
    for key, value in [
        ("noise_std", "-1"),
        ("payloads", [0.0, -2.0]),
        ("kd", "-1..5"),
        ("mass_scale", [0.0]),
        ("beta", "0"),
    ]:
        with pytest.raises(ValueError, match=f"`{key}`"):
            slit2fnn.sweep_plan(preset="sim1", monte_carlo=3, **{key: value})
    with pytest.raises(ValueError, match="batch_size"):
        slit2fnn.sweep(batch_size=0, **PLAN)


def test_a_rows_file_of_no_known_format_is_refused_before_any_run(tmp_path):
    # It was CSV without a word; the CLI's rule, named as given, nothing written.
    for name in ["rows.txt", "rows.parquet"]:
        out = tmp_path / name
        with pytest.raises(ValueError, match=rf"{name}.*\.csv.*\.jsonl"):
            slit2fnn.sweep(out=out, **PLAN)
    assert sorted(p.name for p in tmp_path.iterdir()) == []
    assert slit2fnn._native.sweep_row_format("a.JSONL") == "jsonl"
    assert slit2fnn._native.sweep_row_format("a") == "csv"


def test_the_sweep_module_is_the_module_and_runs_a_sweep():
    import types

    import slit2fnn.sweep as module

    assert isinstance(module, types.ModuleType) and slit2fnn.sweep is module is sweep_module
    assert module.sweep is slit2fnn.run_sweep
    small = dict(preset="sim1", duration=0.05, controllers="pd", payloads=[0.0, 1.0])
    assert slit2fnn.sweep(**small) == slit2fnn.run_sweep(**small) == module.sweep(**small)


def test_a_range_needs_no_string_and_a_tuple_is_values():
    as_text = json.loads(slit2fnn.sweep_plan(preset="sim1", monte_carlo=4, friction_scale="0.5..2", payloads="0,1"))
    as_objects = json.loads(
        slit2fnn.sweep_plan(preset="sim1", monte_carlo=4, friction_scale=slit2fnn.uniform(0.5, 2.0), payloads=(0, 1))
    )
    assert as_text == as_objects
    assert as_objects["axes"]["friction_scale"] == {"range": [0.5, 2.0]}
    assert as_objects["axes"]["payload_kg"] == {"values": [0.0, 1.0]}
    with pytest.raises(ValueError, match="`friction_scale`"):
        slit2fnn.sweep_plan(preset="sim1", monte_carlo=4, friction_scale=slit2fnn.uniform(2.0, 0.5))
    with pytest.raises(TypeError, match="`low` must be a number"):
        slit2fnn.uniform("a", 1.0)


def test_the_command_line_takes_every_option_a_sweep_takes():
    # Its arguments come from the table of run options: the actuator's and
    # the drive's too, with the CLI's units.
    r = subprocess.run([sys.executable, "-m", "slit2fnn.sweep", "--help"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    for flag in slit2fnn.options.table():
        if "sweep" in flag["commands"] and flag["flag"] and flag["keyword"]:
            assert flag["flag"] in r.stdout, flag["flag"]
    for axis in slit2fnn.options.axes():
        assert axis["flag"] in r.stdout
    plan = sweep_module._args(["--out", "x.csv", "--payload", "500g", "--duration", "250ms", "--drive-ki", "40"])
    assert (plan[0].payload, plan[0].duration, plan[0].drive_ki) == (0.5, 0.25, 40.0)


# Class 2 of the hostile-input issue (round three): a sweep's rows file has
# one writer, and resuming takes only rows of the same plan and version.

SMALL = dict(preset="sim1", duration=0.2, controllers="pd", payloads=[0, 1, 2, 3], seed=3)


def test_a_second_sweep_onto_the_same_rows_file_is_refused_naming_the_first(tmp_path):
    out = tmp_path / "rows.csv"
    refusals = []

    def meanwhile(done, total):
        if done == 1:
            # Another plan, here (another open file: flock excludes it) ...
            with pytest.raises(ValueError, match=rf"another sweep \(process {os.getpid()}, 'slit2fnn.sweep'"):
                slit2fnn.sweep(out=out, **dict(SMALL, seed=4))
            # ... and the CLI's sweep, refused before any run (exit 2).
            r = subprocess.run(
                [cli(), "sweep", "--preset", "sim1", "--duration", "0.2s", "--out", str(out)],
                capture_output=True,
                text=True,
            )
            refusals.append((r.returncode, r.stderr))

    rows = slit2fnn.sweep(out=out, batch_size=1, threads=1, progress=meanwhile, **SMALL)
    assert len(rows) == 4
    code, err = refusals[0]
    assert code == 2, err
    assert f"another sweep (process {os.getpid()}, slit2fnn.sweep" in err, err
    # The rows are this plan's only, each once, and resuming reruns nothing.
    assert sorted(r["run"] for r in csv.DictReader(open(out, newline=""))) == ["0", "1", "2", "3"]
    assert slit2fnn.sweep(out=out, **SMALL) == rows


def test_a_sweep_refuses_the_cli_sweeps_rows_file_while_it_runs(tmp_path):
    out = tmp_path / "cli.csv"
    child = subprocess.Popen(
        [cli(), "sweep", "--preset", "sim1", "--monte-carlo", "100000", "--out", str(out)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        record = Path(str(out) + ".sweep.json")
        for _ in range(600):
            if record.exists() and '"running"' in record.read_text():
                break
            time.sleep(0.05)
        with pytest.raises(ValueError, match=rf"another sweep \(process {child.pid}, 'delta-cli sweep'"):
            slit2fnn.sweep(out=out, **SMALL)
    finally:
        child.send_signal(signal.SIGINT)
        child.wait(timeout=60)


@pytest.mark.parametrize(
    "tamper, message",
    [
        (
            lambda lines: lines + [lines[2].replace("1,pd", "99,pd", 1)],
            r"line 6: run 99 is not a run of this sweep's plan",
        ),
        (lambda lines: lines + [lines[2]], r"line 6: run 1 again \(first on line 3\)"),
        (
            lambda lines: [lines[0], lines[1].replace(",0.0,", ",7.0,", 1)] + lines[2:],
            r"line 2: run 0 has payload_kg = 7.0",
        ),
        (lambda lines: [lines[0], "x" + lines[1]] + lines[2:], r"line 2: column run: 'x0' is not an int"),
        (lambda lines: [lines[0].replace("seed", "sead")] + lines[1:], r"line 1: not the header of a sweep's rows"),
    ],
)
def test_resuming_refuses_rows_outside_or_against_the_plan(tmp_path, tamper, message):
    out = tmp_path / "rows.csv"
    slit2fnn.sweep(out=out, **SMALL)
    lines = out.read_text().splitlines()
    out.write_text("\n".join(tamper(lines)) + "\n")
    before = out.read_bytes()
    with pytest.raises(ValueError, match=message) as e:
        slit2fnn.sweep(out=out, **SMALL)
    assert str(e.value).startswith(f"{out} line "), e.value
    assert out.read_bytes() == before, "a refused resume leaves the file as it was"


def test_resuming_refuses_rows_of_another_version_and_json_rows_too(tmp_path):
    out = tmp_path / "rows.jsonl"
    slit2fnn.sweep(out=out, **SMALL)
    record = Path(str(out) + ".sweep.json")
    meta = json.loads(record.read_text())
    assert meta["version"] == slit2fnn.__version__ and meta["writer"]["program"] == "slit2fnn.sweep"
    record.write_text(json.dumps(dict(meta, version="0.0.9")))
    with pytest.raises(ValueError, match=r"written by slit2fnn '0.0.9', this is"):
        slit2fnn.sweep(out=out, **SMALL)
    record.write_text(json.dumps(meta))
    with open(out, "a") as f:
        f.write('{"run": 12}\n')
    with pytest.raises(ValueError, match=r"rows.jsonl line 5: run 12 is not a run"):
        slit2fnn.sweep(out=out, **SMALL)


def test_a_link_planted_at_the_record_or_a_new_rows_file_is_not_followed(tmp_path):
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    out = tmp_path / "rows.csv"
    os.symlink(victim, str(out) + ".sweep.json")
    with pytest.raises(OSError, match="cannot open its sweep record"):
        slit2fnn.sweep(out=out, **SMALL)
    assert victim.read_text() == "precious" and not out.exists()


def test_a_sweeps_rows_may_not_land_on_its_specs_file(tmp_path):
    specs = tmp_path / "runs.jsonl"
    subprocess.run(
        [cli(), "sweep", "--preset", "sim1", "--duration", "0.2s", "--emit-specs", str(specs)],
        check=True,
        capture_output=True,
    )
    before = specs.read_bytes()
    with pytest.raises(ValueError, match=r"is read by this sweep \(`specs`\)"):
        slit2fnn.sweep(str(specs), out=tmp_path / "." / "runs.jsonl")
    assert specs.read_bytes() == before


# Class 7 of the hostile-input issue (round three): Ctrl-C on a local
# cluster, and a scheduler that dies mid-sweep, end in one line that says
# how to resume, without tracebacks.


def _wait_rows(out, n, proc, limit=90):
    t0 = time.monotonic()
    while time.monotonic() - t0 < limit:
        if out.exists() and len(out.read_text().splitlines()) > n:
            return
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.2)
    pytest.fail("the sweep never wrote its rows")


def _messages(err):
    return [line for line in err.splitlines() if line.strip() and not line.startswith("sweep:")]


def test_ctrl_c_on_a_local_cluster_is_one_line_that_says_how_to_resume(tmp_path):
    out = tmp_path / "rows.csv"
    p = subprocess.Popen(
        [sys.executable, "-m", "slit2fnn.sweep", "--local", "2", "--preset", "sim1", "--monte-carlo", "20000"]
        + ["--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    _wait_rows(out, 64, p)
    # The terminal's Ctrl-C goes to every process of the command.
    os.killpg(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "Traceback" not in err and "Warning" not in err, err
    assert _messages(err) == [f"interrupted: the rows done are in {out}; run the same command again to resume"], err


def test_a_scheduler_that_dies_mid_sweep_is_one_line_that_says_how_to_resume(tmp_path):
    pytest.importorskip("distributed")
    sf = tmp_path / "scheduler.json"
    quiet = dict(stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    sched = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--scheduler-file", str(sf), "--port", "0"]
        + ["--no-dashboard"],
        **quiet,
    )
    worker = None
    try:
        t0 = time.monotonic()
        while not (sf.exists() and sf.read_text().strip()):
            assert time.monotonic() - t0 < 60, "the scheduler never started"
            time.sleep(0.1)
        time.sleep(0.3)
        address = json.loads(sf.read_text())["address"]
        worker = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", address, "--nthreads", "1", "--no-dashboard"],
            **quiet,
        )
        out = tmp_path / "rows.csv"
        p = subprocess.Popen(
            [sys.executable, "-m", "slit2fnn.sweep", "--scheduler", address, "--preset", "sim1"]
            + ["--monte-carlo", "20000", "--out", str(out)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        _wait_rows(out, 64, p)
        sched.kill()
        _, err = p.communicate(timeout=120)
    finally:
        sched.kill()
        if worker is not None:
            worker.kill()
    assert p.returncode == 1, err
    assert "Traceback" not in err, err
    last = _messages(err)[-1]
    assert last.endswith(f"the rows done are in {out}; run the same command again to resume"), err
    assert "the Dask cluster failed" in err, err
    # The rows done are kept and resumable.
    assert len(out.read_text().splitlines()) > 64


def test_a_sweep_of_a_hundred_million_runs_starts_in_little_memory(tmp_path):
    # Class 6: the runs are made as batches are submitted, a few per
    # worker at a time, and the done runs are a byte each: 1e8 runs start
    # under a 3 GB address-space limit (a list of their ids alone took 4 GB).
    out = tmp_path / "rows.csv"
    code = (
        "import resource, sys; resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30)); "
        "import runpy; sys.argv = ['slit2fnn.sweep', '--threads', '2', '--preset', 'sim1', "
        f"'--monte-carlo', '100000000', '--out', {str(out)!r}]; "
        "runpy.run_module('slit2fnn.sweep', run_name='__main__')"
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _wait_rows(out, 64, p, limit=120)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert "MemoryError" not in err, err
