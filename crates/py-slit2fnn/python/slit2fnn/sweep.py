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
import asyncio
import csv
import hashlib
import importlib
import itertools
import json
import os
import sys
import time
import types
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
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
            self.ids: Sequence[int] = range(_native.sweep_len(plan))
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

    def identities(self, ids: List[int]) -> Dict[int, Dict[str, Any]]:
        """For each of `ids` that is a run of this sweep, the columns its row
        must have (its controller, seed and swept values)."""
        known = [i for i in ids if 0 <= i < len(self.ids)] if self.kind == "plan" else []
        out: Dict[int, Dict[str, Any]] = {}
        if isinstance(self.payload, str):
            for r in sweep_specs(self.payload, known):
                want = dict(r["point"], controller=r["controller"])
                want["seed"] = r["spec"].get("seed")
                out[r["run"]] = want
            return out
        for i in ids:
            text = self.payload.get(i)
            if text is None:
                continue
            spec = json.loads(text)
            want = {}
            if isinstance(spec, dict):
                if isinstance(spec.get("seed"), int):
                    want["seed"] = spec["seed"]
                kind = spec.get("controller", {})
                if isinstance(kind, dict) and isinstance(kind.get("kind"), str):
                    want["controller"] = kind["kind"]
            out[i] = want
        return out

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
    # utf-8-sig: a byte-order mark some editors write is not a line's JSON.
    with open(path, encoding="utf-8-sig") as f:
        for n, line in enumerate(f, 1):
            if line.strip():
                try:
                    runs.append(json.loads(line))
                except ValueError as e:
                    raise ValueError(f"{os.fspath(path)} line {n}: not a JSON run description ({e})") from None
    return runs


def _same_file(a: "str | os.PathLike[str]", b: "str | os.PathLike[str]") -> bool:
    """Whether paths `a` and `b` are one file (links followed)."""
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)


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
            try:
                out[k] = int(v)
            except ValueError:
                raise ValueError(f"column {k}: {_check.shown(v)} is not an int") from None
        else:
            try:
                out[k] = float(v)
            except ValueError:
                raise ValueError(f"column {k}: {_check.shown(v)} is not a number") from None
    return out


def _parse_json_row(line: str) -> Row:
    try:
        r = json.loads(line)
    except ValueError as e:
        raise ValueError(f"not a JSON row ({e})") from None
    if not isinstance(r, dict) or not isinstance(r.get("run"), int) or isinstance(r.get("run"), bool):
        raise ValueError("not a row with an int `run`")
    return r


class _Done:
    """Which runs of `n` are done: a byte a run (a plan's ids are 0 to
    n - 1), or a set for other ids."""

    def __init__(self, n: int) -> None:
        self.flags = bytearray(n)
        self.other: set[int] = set()
        self.count = 0

    def __contains__(self, run: int) -> bool:
        return bool(self.flags[run]) if 0 <= run < len(self.flags) else run in self.other

    def add(self, run: int) -> None:
        if run in self:
            return
        if 0 <= run < len(self.flags):
            self.flags[run] = 1
        else:
            self.other.add(run)
        self.count += 1


#: Open flags that never follow a symbolic link at the last name (and
#: keep the descriptor from child processes), where the system has them.
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)


def _lock(fd: int) -> bool:
    """Takes the advisory lock of the sweep record `fd` without waiting
    (``flock``, the lock ``delta-cli sweep`` takes on the same file);
    False when another process holds it. Without ``fcntl`` (Windows) there
    is no lock to take."""
    try:
        import fcntl
    except ImportError:
        return True
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    return True


def _writer(meta: Dict[str, Any]) -> str:
    """ " (process 123, slit2fnn.sweep 0.1.0)" from a record, or nothing."""
    w = meta.get("writer")
    if not isinstance(w, dict) or not isinstance(w.get("pid"), int):
        return ""
    program = w.get("program")
    if isinstance(program, str):
        return f" (process {w['pid']}, {_check.shown(program)} {_check.shown(meta.get('version', '?'))})"
    return f" (process {w['pid']})"


class _RowFile:
    """The rows file of a sweep and its record (``OUT.sweep.json``: the plan's
    fingerprint, the slit2fnn version, the writing process). The record is
    locked while the sweep runs, so that a second sweep onto the same `out`
    (here or from ``delta-cli sweep``) is refused, naming the first. Resumed,
    the file is repaired after a crash (a half-written last line is dropped)
    and read for the runs already done; every row must be a run of this plan
    that agrees with it (its controller, seed and swept values), and no run
    may appear twice. Then rows are appended batch by batch."""

    def __init__(self, out: Any, work: "_Work", keep: bool = True) -> None:
        self.path = _check.path("out", out)
        self.kept = _Kept(len(work.ids), keep)
        # CSV or JSON lines by the name, by the CLI's rule (another
        # extension is a ValueError before any run).
        self.json = _native.sweep_row_format(self.path) == "jsonl"
        self.sidecar = self.path + ".sweep.json"
        try:
            self.lock_fd = os.open(self.sidecar, os.O_RDWR | os.O_CREAT | _NOFOLLOW, 0o666)
        except OSError as e:
            raise OSError(e.errno, f"{self.path}: cannot open its sweep record {self.sidecar} ({e.strerror})") from None
        try:
            self._open(work)
        except BaseException:
            os.close(self.lock_fd)
            raise

    def _record(self) -> Dict[str, Any]:
        os.lseek(self.lock_fd, 0, os.SEEK_SET)
        data = b""
        while chunk := os.read(self.lock_fd, 1 << 16):
            data += chunk
        try:
            meta = json.loads(data.decode("utf-8"))
        except ValueError:
            return {}
        return meta if isinstance(meta, dict) else {}

    def _write_record(self, meta: Dict[str, Any]) -> None:
        os.ftruncate(self.lock_fd, 0)
        os.lseek(self.lock_fd, 0, os.SEEK_SET)
        os.write(self.lock_fd, json.dumps(meta).encode())
        os.fsync(self.lock_fd)

    def _open(self, work: "_Work") -> None:
        if not _lock(self.lock_fd):
            raise ValueError(
                f"{self.path} is being written by another sweep{_writer(self._record())}: "
                "wait for it to end, or give another `out`"
            )
        version = _native.__version__
        me = {"program": "slit2fnn.sweep", "pid": os.getpid()}
        if os.path.lexists(self.path):
            if not os.path.isfile(self.path):
                raise ValueError(f"{self.path} is not a regular file: a sweep's rows file must be one")
            meta = self._record()
            if meta.get("fingerprint") != work.fingerprint:
                raise ValueError(
                    f"{self.path} holds rows of another sweep (or was not written by "
                    "slit2fnn.sweep): give another `out`, or remove the file to start over"
                )
            if meta.get("version") != version:
                raise ValueError(
                    f"{self.path} was written by slit2fnn {_check.shown(meta.get('version'))}, "
                    f"this is {version}: rows of two versions may differ; give another `out`, "
                    "or remove the file to start over"
                )
            # Checked first, repaired after: a refused file is left as it was.
            self._read(work)
            self._repair()
            self._write_record(dict(meta, writer=me))
            self.file = open(self.path, "a", newline="", encoding="utf-8")
        else:
            self._write_record(
                {"fingerprint": work.fingerprint, "runs": len(work.ids), "version": version, "writer": me}
            )
            fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW, 0o666)
            self.file = os.fdopen(fd, "a", newline="", encoding="utf-8")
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

    def _read(self, work: "_Work") -> None:
        try:
            self._read_text(work)
        except UnicodeDecodeError as e:
            raise ValueError(f"{self.path}: not UTF-8 text ({e.reason} at byte {e.start})") from None

    def _read_text(self, work: "_Work") -> None:
        with open(self.path, newline="", encoding="utf-8") as f:
            # Whole lines only: a last line without its end is what a crash
            # cut short, dropped by the repair once the rest is accepted.
            whole = (line for line in f if line.endswith("\n"))
            if self.json:
                numbered: Iterator[Tuple[int, Any]] = ((n, line) for n, line in enumerate(whole, 1) if line.strip())
                self._take_rows(numbered, _parse_json_row, work)
            else:
                reader = csv.DictReader(whole)
                if reader.fieldnames is not None and tuple(reader.fieldnames) != ROW_FIELDS:
                    raise ValueError(
                        f"{self.path} line 1: not the header of a sweep's rows ({_check.shown(reader.fieldnames)})"
                    )
                self._take_rows(((reader.line_num, r) for r in reader), _parse_csv_row, work)

    def _take_rows(self, numbered: Iterator[Tuple[int, Any]], parse: Callable[[Any], Row], work: "_Work") -> None:
        """Reads the rows, checked against the plan a chunk at a time (a
        resumed sweep of millions of runs never holds their descriptions)."""
        first_line: Dict[int, int] = {}
        while True:
            chunk: List[Tuple[int, Row]] = []
            for n, raw in numbered:
                try:
                    r = parse(raw)
                except ValueError as e:
                    raise ValueError(f"{self.path} line {n}: {e}") from None
                run = r.get("run")
                if not isinstance(run, int) or isinstance(run, bool):
                    raise ValueError(f"{self.path} line {n}: no run id")
                if run in self.kept.done:
                    again = f" (first on line {first_line[run]})" if run in first_line else ""
                    raise ValueError(f"{self.path} line {n}: run {run} again{again}")
                self.kept.add(r)
                if len(first_line) < 1 << 16:
                    first_line[run] = n
                chunk.append((n, r))
                if len(chunk) == 4096:
                    break
            if not chunk:
                return
            expected = work.identities([r["run"] for _, r in chunk])
            runs = f" (0 to {len(work.ids) - 1})" if work.kind == "plan" else ""
            for n, r in chunk:
                run = r["run"]
                want = expected.get(run)
                if want is None:
                    raise ValueError(f"{self.path} line {n}: run {run} is not a run of this sweep's plan{runs}")
                for k, v in want.items():
                    if r.get(k) != v:
                        raise ValueError(
                            f"{self.path} line {n}: run {run} has {k} = {_check.shown(r.get(k))}, "
                            f"the plan's run {run} has {_check.shown(v)}: the file holds rows of another plan"
                        )

    def _sync(self) -> None:
        self.file.flush()
        os.fsync(self.file.fileno())

    def write(self, rows: List[Row]) -> List[Row]:
        """Appends the rows of runs not done yet and keeps them
        (:class:`_Kept`); returns them (a batch Dask ran twice counts once)."""
        fresh = self.kept.take(rows)
        for r in fresh:
            if self.csv is None:
                self.file.write(json.dumps(r) + "\n")
            else:
                self.csv.writerow(r)
        self._sync()
        return fresh

    def close(self) -> None:
        self.file.close()
        os.close(self.lock_fd)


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
    rows, _, _ = _sweep(specs, client, out, mcap_dir, batch_size, threads, progress, True, dict(options))
    return rows


def _batches(work: _Work, done: "_Done", size: int) -> Iterator[List[int]]:
    """The runs not done yet, `size` at a time, made as they are taken."""
    batch: List[int] = []
    for i in work.ids:
        if i not in done:
            batch.append(i)
            if len(batch) == size:
                yield batch
                batch = []
    if batch:
        yield batch


# Long on purpose: the checks, then the two ways of running the batches
# (a Dask client, this machine's threads), each with a bounded number of
# batches in flight.
def _sweep(
    specs: Any,
    client: Any,
    out: Optional[Path],
    mcap_dir: Optional[Path],
    batch_size: int,
    threads: Optional[int],
    progress: Union[bool, ProgressFn, None],
    keep: bool,
    options: Dict[str, Any],
) -> Tuple[List[Row], int, int]:
    """:func:`sweep`, returning the rows (with `keep`; none without) and how
    many runs are done and failed. Batches are made as they are submitted,
    a few per worker at a time: a sweep of millions of runs holds a byte a
    run, not a task a batch."""
    batch_size = _check.count("batch_size", batch_size)
    threads = None if threads is None else _check.count("threads", threads)
    work = _Work(specs, options)
    if out is not None and isinstance(specs, (str, os.PathLike)) and _same_file(out, specs):
        raise ValueError(
            f"{os.fspath(out)}: is read by this sweep (`specs`) and would be written as its rows (`out`): "
            "give the output another name"
        )
    logs = None
    if mcap_dir is not None:
        logs = _check.path("mcap_dir", mcap_dir)
        os.makedirs(logs, exist_ok=True)
    rows_file = _RowFile(out, work, keep) if out is not None else None
    # Without a rows file the rows are kept here (they are the result).
    kept = rows_file.kept if rows_file is not None else _Kept(len(work.ids), True)
    bar = _Progress(progress, len(work.ids), kept.done.count)
    batches = _batches(work, kept.done, batch_size)

    def take(batch_rows: List[Row]) -> None:
        fresh = rows_file.write(batch_rows) if rows_file is not None else kept.take(batch_rows)
        bar.add(len(fresh))

    try:
        if client is not None:
            # Dask has no type information: its module as Any.
            distributed: Any = importlib.import_module("distributed")
            # A key of its own: a finished sweep with the same plan must not
            # release this one's copy.
            payload = client.scatter(work.payload, broadcast=True, hash=False)
            cores = sum(client.nthreads().values()) or 1

            def submit(batch: List[int]) -> Any:
                return client.submit(_run_batch, work.kind, payload, batch, logs, pure=False)

            pending = [submit(b) for b in itertools.islice(batches, 4 * cores)]
            flow = distributed.as_completed(pending)
            try:
                for f in flow:
                    take(f.result())
                    for b in itertools.islice(batches, 1):
                        flow.add(submit(b))
            except BaseException:
                client.cancel(list(flow.futures))
                raise
        else:
            workers = threads or os.cpu_count() or 1
            with ThreadPoolExecutor(max_workers=workers) as pool:
                try:
                    running = {
                        pool.submit(_run_batch, work.kind, work.payload, b, logs)
                        for b in itertools.islice(batches, 2 * workers)
                    }
                    while running:
                        finished, running = wait(running, return_when=FIRST_COMPLETED)
                        for t in finished:
                            take(t.result())
                        for b in itertools.islice(batches, len(finished)):
                            running.add(pool.submit(_run_batch, work.kind, work.payload, b, logs))
                finally:
                    for t in running:
                        t.cancel()
    finally:
        if rows_file:
            rows_file.close()
    return [kept.rows[i] for i in sorted(kept.rows)], kept.done.count, kept.failed


class _Kept:
    """What a sweep holds of its rows: which runs are done (:class:`_Done`, a
    byte a run), how many failed, and with `keep` the rows themselves (what
    :func:`sweep` returns; the command line needs only the counts, so that a
    sweep of millions of runs holds a byte a run)."""

    def __init__(self, n: int, keep: bool) -> None:
        self.done = _Done(n)
        self.failed = 0
        self.keep = keep
        self.rows: Dict[int, Row] = {}

    def add(self, r: Row) -> None:
        """Keeps row `r`, whose run is not done yet."""
        self.done.add(r["run"])
        self.failed += r.get("error") is not None
        if self.keep:
            self.rows[r["run"]] = r

    def take(self, rows: List[Row]) -> List[Row]:
        """Keeps the rows of runs not done yet; returns them."""
        fresh = [r for r in rows if r["run"] not in self.done]
        for r in fresh:
            self.add(r)
        return fresh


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


def _quiet_dask() -> None:
    """Silences Dask's own logging: once a sweep is interrupted or its
    cluster is gone, the cluster's shutdown reports (lost workers, closed
    connections) are noise around the one line that says what to do."""
    import logging

    # Dask sets levels on its loggers one by one: off for all of them (the
    # program is about to end).
    logging.disable(logging.CRITICAL)


def _start_local_cluster(n: int) -> Tuple[Any, Any]:
    """A local cluster of `n` worker processes and its client. The workers
    start with Ctrl-C ignored: the terminal sends it to every process of
    the command, and this process, not each worker, ends the sweep (a
    worker interrupted prints its own traceback)."""
    import signal

    distributed: Any = importlib.import_module("distributed")
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    # The workers' own logging (read from the environment they start with)
    # says only errors: a batch cancelled at Ctrl-C is not one.
    env = os.environ.get("DASK_LOGGING")
    os.environ["DASK_LOGGING"] = repr(
        {"distributed": "info", "distributed.worker": "error", "distributed.nanny": "error", "tornado": "critical"}
    )
    try:
        # Its scheduler's HTTP server takes another port when another
        # cluster holds the usual one, and warns: nothing for the user to do.
        warnings.filterwarnings("ignore", message="Port .* is already in use")
        cluster = distributed.LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None, worker_dashboard_address=None
        )
    finally:
        signal.signal(signal.SIGINT, previous)
        if env is None:
            del os.environ["DASK_LOGGING"]
        else:
            os.environ["DASK_LOGGING"] = env
    return cluster, distributed.Client(cluster)


def main(argv: Optional[List[str]] = None) -> int:
    """``python -m slit2fnn.sweep``: exit 0, 1 when every run failed or the
    cluster failed, 2 for bad input, 130 when interrupted (the rows done
    are kept; the same command resumes)."""
    a, keys = _args(argv)
    options = {k: getattr(a, k) for k in keys if getattr(a, k) is not None}
    cluster = client = None
    resume = f"the rows done are in {a.out}; run the same command again to resume"
    try:
        if a.local:
            cluster, client = _start_local_cluster(a.local)
        elif a.scheduler:
            distributed: Any = importlib.import_module("distributed")
            client = distributed.Client(a.scheduler)
            print(f"dashboard: {client.dashboard_link}", file=sys.stderr)
        _, done, failed = _sweep(a.specs, client, a.out, a.mcap_dir, a.batch_size, a.threads, True, False, options)
    except KeyboardInterrupt:
        _quiet_dask()
        print(f"\ninterrupted: {resume}", file=sys.stderr)
        return 130
    except (ValueError, TypeError, OSError) as e:
        if client is None or not _from_dask(e):
            print(f"error: {e}", file=sys.stderr)
            return 2
        _quiet_dask()
        print(f"\nerror: the Dask cluster failed ({type(e).__name__}: {e}); {resume}", file=sys.stderr)
        return 1
    except (Exception, asyncio.CancelledError) as e:
        if client is None:
            raise
        # A scheduler or worker gone mid-sweep (a cancelled future, a
        # closed connection): the rows done are on disk.
        _quiet_dask()
        print(f"\nerror: the Dask cluster failed ({type(e).__name__}: {e}); {resume}", file=sys.stderr)
        return 1
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    print(f"sweep: {done} runs ({failed} failed) in {a.out}")
    return 1 if done and failed == done else 0


def _from_dask(e: BaseException) -> bool:
    """Whether `e` comes from Dask's machinery (a closed connection is an
    OSError there), not from the sweep's own checks."""
    return type(e).__module__.split(".")[0] in ("distributed", "tornado", "asyncio")


class _CallableModule(types.ModuleType):
    """This module, callable as :func:`sweep`: ``slit2fnn.sweep(...)`` runs a
    sweep while ``import slit2fnn.sweep`` gives the module."""

    def __call__(self, *args: Any, **kwargs: Any) -> List[Row]:
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule

if __name__ == "__main__":
    sys.exit(main())
