"""Sweeps of runs on this machine's threads or on a Dask cluster.

The runs are the expansion of a plan -- the same runs as ``delta-cli sweep``
for the same arguments -- or run descriptions you give. Each run gives one
plain row: the report's figures, the swept values and the run's seed (a run
that fails is a row with its ``error``). Rows are appended to ``out`` (CSV
for ``.csv`` or no extension, JSON lines for ``.json``/``.jsonl``; another
extension is a ``ValueError``) as batches finish, so a crash loses
nothing finished, and a sweep started again with the same ``out`` skips the
runs already written.

On a cluster each task is a batch of runs, not one run, so that scheduling
does not dominate; a worker expands its own runs from the plan, so the
client never holds a million run descriptions. A batch lost with a worker
is run again by Dask; its rows are written once, when it completes.

``import slit2fnn.sweep`` gives this module; :func:`sweep` (also
``slit2fnn.run_sweep``) runs a sweep, and the module itself is callable as
``slit2fnn.sweep(...)``. A Monte Carlo range is :func:`uniform` or a
string ``"LO..HI"``; a list or a tuple is the axis' values.

From the shell::

    python -m slit2fnn.sweep --scheduler tcp://HOST:8786 --preset sim1 \\
        --monte-carlo 100000 --payloads 0..5 --out results.jsonl

See ``docs/CLUSTER.md``.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import importlib
import json
import os
import sys
import time
import types
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ThreadPoolExecutor
from concurrent.futures import as_completed as _threads_completed
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Tuple, Union

from . import _check, _native
from .options import axes as _axes
from .options import table as _table

if TYPE_CHECKING:
    from typing_extensions import Unpack

    from .options import Path, SweepOptions

#: A row of a sweep: the run, its controller, swept values, seed and figures.
Row = Dict[str, Any]

#: The columns of a row, in order (the CSV header of ``delta-cli sweep``).
ROW_FIELDS = tuple(_native.sweep_row_fields())

_INT_FIELDS = {"run", "seed", "guard_total"}
_STR_FIELDS = {"controller", "error"}

#: Runs per task by default: a sim-1 run takes 6–8 ms of CPU (its
#: workspace walk, shared by the batch's runs, once), so a batch takes
#: about half a second, long against the scheduler's few milliseconds.
DEFAULT_BATCH = 64


@dataclass(frozen=True)
class Uniform:
    """A sweep axis drawn uniformly in ``[low, high]`` by a Monte Carlo
    (:func:`uniform`); the plan writes it ``{"range": [low, high]}``."""

    low: float
    high: float

    def axis(self) -> Dict[str, List[float]]:
        """The axis as a plan writes it."""
        return {"range": [self.low, self.high]}


def uniform(low: float, high: float) -> Uniform:
    """A Monte Carlo range for a sweep axis: ``friction_scale=uniform(0.5, 2.0)``
    (a list or a tuple is the axis' values instead)."""
    lo, hi = _check.number("low", low), _check.number("high", high)
    return Uniform(lo, hi)


def sweep_plan(spec: Optional[Union[Dict[str, Any], Path]] = None, **options: Unpack[SweepOptions]) -> str:
    """The plan of a sweep (JSON text), from a run description ``spec`` (dict
    or file) and the run's keywords a sweep takes (``slit2fnn.options.table()``),
    and the sweep's own: ``controllers``, each sweep axis' keyword
    (``slit2fnn.options.axes()``: a list of values, :func:`uniform`, or a string
    ``"0,2,5"`` / ``"LO..HI"``) and ``monte_carlo`` (draws per controller)."""
    given: Dict[str, Any] = {k: (v.axis() if isinstance(v, Uniform) else v) for k, v in options.items()}
    return _native.sweep_plan(spec, **given)


def sweep_specs(plan_json: str, ids: Optional[Iterable[int]] = None) -> List[Dict[str, Any]]:
    """The runs of a plan (all, or those of ``ids``) as dicts of ``run``,
    ``controller``, ``point`` and ``spec``: what ``delta-cli sweep
    --emit-specs`` writes."""
    if not isinstance(plan_json, str):
        raise TypeError(f"`plan_json` must be the JSON text of sweep_plan(...), got {_check.shown(plan_json)}")
    if ids is None:
        ids = range(_native.sweep_len(plan_json))
    return _native.sweep_specs(plan_json, list(ids))


def _run_batch(kind: str, payload: Any, ids: List[int], mcap_dir: Optional[str]) -> List[Row]:
    """One task: the rows of runs ``ids`` (a module-level function, so that
    Dask's workers can import it)."""
    if kind == "plan":
        return _native.sweep_runs(payload, list(ids), mcap_dir)
    return _native.run_rows([(i, payload[i]) for i in ids], mcap_dir)


class _Work:
    """What a sweep runs: a plan, or given descriptions by run id."""

    def __init__(self, specs: Any, options: Dict[str, Any]) -> None:
        self.payload: Union[str, Dict[int, str]]
        if specs is None:
            self.kind = "plan"
            plan = sweep_plan(**options)
            self.payload = plan
            self.ids = list(range(_native.sweep_len(plan)))
            text = plan
        else:
            if options:
                raise TypeError(
                    "give run descriptions (`specs`) or a plan's keywords, not both: " + ", ".join(sorted(options))
                )
            self.kind = "specs"
            given = dict(self._items(specs))
            self.payload = given
            self.ids = sorted(given)
            text = "\n".join(f"{i} {given[i]}" for i in self.ids)
        self.fingerprint = hashlib.sha256(text.encode()).hexdigest()

    @staticmethod
    def _items(specs: Any) -> Iterator[Tuple[int, str]]:
        if isinstance(specs, (str, os.PathLike)):
            specs = _spec_lines(specs)
        elif isinstance(specs, dict):
            specs = [specs]
        elif not isinstance(specs, Iterable):
            raise TypeError(
                "`specs` must be run descriptions (dicts), an iterable of them or the path "
                f"of a `delta-cli sweep --emit-specs` file, got {_check.shown(specs)}"
            )
        seen = set()
        for k, s in enumerate(specs):
            # A line of `delta-cli sweep --emit-specs` carries its run id.
            if isinstance(s, dict) and "spec" in s and "run" in s:
                run, s = int(s["run"]), s["spec"]
            else:
                run = k
            if run in seen:
                raise ValueError(f"run {run} is given twice")
            seen.add(run)
            yield run, s if isinstance(s, str) else json.dumps(s)


def _spec_lines(path: Path) -> List[Any]:
    """The runs of a `delta-cli sweep --emit-specs` file, a JSON value a line."""
    runs = []
    with open(path, encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            if line.strip():
                try:
                    runs.append(json.loads(line))
                except ValueError as e:
                    raise ValueError(f"{os.fspath(path)} line {n}: not a JSON run description ({e})") from None
    return runs


def _count_arg(text: str) -> int:
    """argparse's type for a count option: an int of at least 1."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an int") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is outside [1, inf)")
    return value


def _parse_csv_row(r: Dict[str, str]) -> Row:
    out: Row = {}
    for k in ROW_FIELDS:
        v = r.get(k, "")
        if k in _STR_FIELDS:
            out[k] = v if v != "" else None
        elif v == "":
            out[k] = None
        elif k in _INT_FIELDS:
            out[k] = int(v)
        else:
            out[k] = float(v)
    return out


class _RowFile:
    """The rows file: repaired after a crash (a half-written last line is
    dropped), read for the runs already done, appended to batch by batch."""

    def __init__(self, out: Any, fingerprint: str, runs: int) -> None:
        self.path = _check.path("out", out)
        # CSV or JSON lines by the name, by the CLI's rule (another
        # extension is a ValueError before any run).
        self.json = _native.sweep_row_format(self.path) == "jsonl"
        self.sidecar = self.path + ".sweep.json"
        self.rows: Dict[int, Row] = {}
        if os.path.exists(self.path):
            try:
                with open(self.sidecar, encoding="utf-8") as f:
                    meta = json.load(f)
            except (OSError, ValueError):
                meta = {}
            if meta.get("fingerprint") != fingerprint:
                raise ValueError(
                    f"{self.path} holds rows of another sweep (or was not written by "
                    "slit2fnn.sweep): give another `out`, or remove the file to start over"
                )
            self._repair()
            self._read()
        else:
            with open(self.sidecar, "w", encoding="utf-8") as f:
                json.dump({"fingerprint": fingerprint, "runs": runs}, f)
        self.file = open(self.path, "a", newline="", encoding="utf-8")
        self.csv: Optional[csv.DictWriter[str]] = None
        if not self.json:
            self.csv = csv.DictWriter(self.file, fieldnames=ROW_FIELDS, lineterminator="\n")
            if self.file.tell() == 0:
                self.csv.writeheader()
                self._sync()

    def _repair(self) -> None:
        with open(self.path, "rb+") as f:
            data = f.read()
            if data and not data.endswith(b"\n"):
                f.truncate(data.rfind(b"\n") + 1)

    def _read(self) -> None:
        with open(self.path, newline="", encoding="utf-8") as f:
            if self.json:
                rows = [json.loads(line) for line in f if line.strip()]
            else:
                rows = [_parse_csv_row(r) for r in csv.DictReader(f)]
        for r in rows:
            self.rows[r["run"]] = r

    def _sync(self) -> None:
        self.file.flush()
        os.fsync(self.file.fileno())

    def write(self, rows: List[Row]) -> None:
        for r in rows:
            if r["run"] in self.rows:
                continue  # a batch Dask ran twice: its rows count once
            if self.csv is None:
                self.file.write(json.dumps(r) + "\n")
            else:
                self.csv.writerow(r)
            self.rows[r["run"]] = r
        self._sync()

    def close(self) -> None:
        self.file.close()


#: A progress report: ``progress(done, total)``.
ProgressFn = Callable[[int, int], Any]


class _Progress:
    def __init__(self, progress: Union[bool, ProgressFn, None], total: int, done: int) -> None:
        self.user = progress if callable(progress) else None
        self.text = progress is True or (progress is None and sys.stderr.isatty())
        self.total, self.done, self.start, self.last = total, done, time.monotonic(), 0.0

    def add(self, n: int) -> None:
        self.done += n
        if self.user:
            self.user(self.done, self.total)
        now = time.monotonic()
        if self.text and (now - self.last > 1.0 or self.done == self.total):
            self.last = now
            rate = (self.done) / max(now - self.start, 1e-9)
            eta = (self.total - self.done) / rate if rate > 0 else float("inf")
            print(
                f"\rsweep: {self.done}/{self.total} runs ({100 * self.done / max(self.total, 1):.1f} %), "
                f"{rate:.0f} runs/s, {eta:.0f} s left",
                end="",
                file=sys.stderr,
                flush=True,
            )
            if self.done == self.total:
                print(file=sys.stderr)


def sweep(
    specs: Any = None,
    *,
    client: Any = None,
    out: Optional[Path] = None,
    mcap_dir: Optional[Path] = None,
    batch_size: int = DEFAULT_BATCH,
    threads: Optional[int] = None,
    progress: Union[bool, ProgressFn, None] = None,
    **options: Unpack[SweepOptions],
) -> List[Row]:
    """Runs a sweep and returns its rows (dicts, in run order).

    ``specs``: run descriptions (a dict, an iterable of them, or the path of a
    ``delta-cli sweep --emit-specs`` file); without them the keywords make a
    plan (see :func:`sweep_plan`), expanded like ``delta-cli sweep``.
    ``client``: a ``dask.distributed.Client``; without one, ``threads`` threads
    (default: one per core) run the batches here, the GIL released.
    ``out``: the rows file, appended to as batches finish; run again, the
    sweep skips the runs it already holds. ``mcap_dir``: a folder (shared by
    the workers) for one MCAP log per run, ``run-000042.mcap``.
    ``batch_size``: runs per task. ``progress``: ``True`` for a text line on
    standard error (the default on a terminal), or a callable
    ``progress(done, total)``.
    """
    batch_size = _check.count("batch_size", batch_size)
    threads = None if threads is None else _check.count("threads", threads)
    work = _Work(specs, dict(options))
    logs = None
    if mcap_dir is not None:
        logs = _check.path("mcap_dir", mcap_dir)
        os.makedirs(logs, exist_ok=True)
    rows_file = _RowFile(out, work.fingerprint, len(work.ids)) if out is not None else None
    rows = dict(rows_file.rows) if rows_file else {}
    todo = [i for i in work.ids if i not in rows]
    batches = [todo[k : k + batch_size] for k in range(0, len(todo), batch_size)]
    bar = _Progress(progress, len(work.ids), len(rows))

    def take(batch_rows: List[Row]) -> None:
        fresh = [r for r in batch_rows if r["run"] not in rows]
        if rows_file:
            rows_file.write(fresh)
        for r in fresh:
            rows[r["run"]] = r
        bar.add(len(fresh))

    try:
        if client is not None:
            # Dask has no type information: its module as Any.
            distributed: Any = importlib.import_module("distributed")
            as_completed = distributed.as_completed
            # A key of its own: a finished sweep with the same plan must not
            # release this one's copy.
            payload = client.scatter(work.payload, broadcast=True, hash=False)
            futures = [client.submit(_run_batch, work.kind, payload, b, logs, pure=False) for b in batches]
            try:
                for f in as_completed(futures):
                    take(f.result())
            except BaseException:
                client.cancel(futures)
                raise
        else:
            pool = ThreadPoolExecutor(max_workers=threads or os.cpu_count() or 1)
            try:
                tasks = [pool.submit(_run_batch, work.kind, work.payload, b, logs) for b in batches]
                for t in _threads_completed(tasks):
                    take(t.result())
            finally:
                pool.shutdown(wait=True, cancel_futures=True)
    finally:
        if rows_file:
            rows_file.close()
    return [rows[i] for i in sorted(rows)]


def _from_text(name: str) -> Callable[[str], Any]:
    """argparse's type for option ``name``: its text as the command line
    writes it (units where it has them)."""

    def parse(text: str) -> Any:
        try:
            return _native.option_from_text(name, text)
        except ValueError as e:
            raise argparse.ArgumentTypeError(str(e)) from None

    return parse


def _args(argv: Optional[List[str]]) -> Tuple[argparse.Namespace, List[str]]:
    """The command line, and the keywords of the sweep's plan it may set
    (the run options a sweep takes and the axes, from the one table)."""
    p = argparse.ArgumentParser(
        prog="python -m slit2fnn.sweep",
        description="A sweep of delta-dyn runs on this machine or a Dask cluster: one row per run, "
        "appended to --out as batches finish; run again with the same --out to resume. "
        "Quantities take the units delta-cli takes (2kg, 500ms), SI without.",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument("--scheduler", metavar="ADDRESS", help="a Dask scheduler, e.g. tcp://HOST:8786")
    where.add_argument("--local", type=_count_arg, metavar="N", help="start a local Dask cluster of N worker processes")
    p.add_argument("--threads", type=_count_arg, help="without a cluster: threads here [default: one per core]")
    p.add_argument("--out", required=True, help="rows file: .csv, or .jsonl for JSON lines")
    p.add_argument("--mcap-dir", help="a folder for one MCAP log per run (shared by the workers)")
    p.add_argument("--batch-size", type=_count_arg, default=DEFAULT_BATCH, help="runs per task [default: %(default)s]")
    p.add_argument("--specs", metavar="FILE", help="run the descriptions of `delta-cli sweep --emit-specs`")
    p.add_argument("--controllers", help="comma-separated controllers")
    p.add_argument("--monte-carlo", type=int, help="Monte Carlo draws per controller (ranges LO..HI)")
    keys = ["controllers", "monte_carlo"]
    base = p.add_mutually_exclusive_group()
    for o in _table():
        if "sweep" not in o["commands"] or o["flag"] is None or o["keyword"] is None:
            continue
        helptext = o["help"] + (f" [{o['unit']}]" if o["unit"] else "")
        group = base if o["group"] == "base" else p
        if o["switch_flag_sets"] is not None:
            group.add_argument(
                o["flag"], dest=o["keyword"], action="store_const", const=o["switch_flag_sets"], help=helptext
            )
        else:
            group.add_argument(
                o["flag"], dest=o["keyword"], type=_from_text(o["name"]), choices=o["choices"], help=helptext
            )
        keys.append(o["keyword"])
    for a in _axes():
        p.add_argument(a["flag"], dest=a["keyword"], help=f"{a['help']}: values (0,2,5) or a range LO..HI")
        keys.append(a["keyword"])
    return p.parse_args(argv), keys


def main(argv: Optional[List[str]] = None) -> int:
    a, keys = _args(argv)
    options = {k: getattr(a, k) for k in keys if getattr(a, k) is not None}
    cluster = client = None
    try:
        if a.scheduler or a.local:
            distributed: Any = importlib.import_module("distributed")
            Client, LocalCluster = distributed.Client, distributed.LocalCluster
            if a.local:
                cluster = LocalCluster(n_workers=a.local, threads_per_worker=1, processes=True, dashboard_address=None)
                client = Client(cluster)
            else:
                client = Client(a.scheduler)
                print(f"dashboard: {client.dashboard_link}", file=sys.stderr)
        rows = sweep(
            a.specs,
            client=client,
            out=a.out,
            mcap_dir=a.mcap_dir,
            batch_size=a.batch_size,
            threads=a.threads,
            progress=True,
            **options,
        )
    except KeyboardInterrupt:
        print(f"\ninterrupted: the rows done are in {a.out}; run the same command again to resume", file=sys.stderr)
        return 130
    except (ValueError, TypeError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    failed = sum(1 for r in rows if r["error"])
    print(f"sweep: {len(rows)} runs ({failed} failed) in {a.out}")
    return 1 if rows and failed == len(rows) else 0


class _CallableModule(types.ModuleType):
    """This module, callable as :func:`sweep`: ``slit2fnn.sweep(...)`` runs a
    sweep while ``import slit2fnn.sweep`` gives the module."""

    def __call__(self, *args: Any, **kwargs: Any) -> List[Row]:
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule

if __name__ == "__main__":
    sys.exit(main())
