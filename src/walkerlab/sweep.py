"""Parameter studies: one function evaluated over many points, in chunks, on an executor.

Brute-force bifurcation diagrams, basins of attraction and Lyapunov maps evaluate the same
function at thousands of independent points. :func:`sweep` splits the points into chunks and
runs them

* in this process (``executor="serial"``),
* on local worker processes (``executor="processes"``, the default), or
* on a ``dask.distributed`` cluster: pass a ``distributed.Client`` (for example one of a
  ``LocalCluster``) or a scheduler address such as ``"tcp://10.0.0.5:8786"``.

Every executor gives bit-identical results, returned in the order of the points. With a
``store`` folder each finished chunk is written at once (JSON, atomic rename, no pickle), so
an interrupted study resumes where it stopped and a repeated one is read back. A point whose
evaluation raises is reported with its parameters (:class:`~walkerlab.errors.SweepError`), or
kept as a NaN entry with its error message (``on_error="record"``); it is never dropped.

The function is sent to the workers with ``cloudpickle``: functions defined in a notebook
work. Build expensive objects (a compiled model) inside the function through a cached
factory, e.g. ``functools.lru_cache`` on a module-level function, so that each worker builds
them once rather than once per point. On worker processes and dask workers the first point
runs alone, before the others start, so that code compiled with numba's ``cache=True`` is
compiled and written to its cache once rather than by every worker at the same time (on a
cluster whose machines have caches of their own, this helps the first machine only).
"""

from __future__ import annotations

import faulthandler
import inspect
import itertools
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .errors import ModelError, SweepError
from .progress import Progress
from .io import canonical_sha256, digest, to_jsonable, write_json_atomic
from .validation import is_count

__all__ = ["Grid", "grid", "sweep", "SweepResult"]


@dataclass(frozen=True)
class Grid:
    """A Cartesian grid of points: ``points`` in C order (the last axis varies fastest)."""

    axes: dict
    points: tuple

    @property
    def shape(self) -> tuple:
        return tuple(len(v) for v in self.axes.values())

    def __len__(self) -> int:
        return len(self.points)


def grid(**axes: Sequence[float]) -> Grid:
    """The Cartesian product of named axes, e.g. ``grid(x0=np.linspace(-1, 1, 50), v0=[0, 1])``.

    Returns
    -------
    Grid
        ``points`` is a tuple of dicts (one value per axis, Python floats or ints); a
        :class:`SweepResult` of a grid reshapes its values to ``Grid.shape``.
    """
    if not axes:
        raise ModelError("grid() needs at least one named axis, e.g. grid(x=[0.1, 0.2])")
    clean = {}
    for name, values in axes.items():
        vals = [to_jsonable(v) for v in np.asarray(values).ravel()]
        if not vals:
            raise ModelError(f"grid axis {name!r} is empty")
        clean[name] = vals
    names = list(clean)
    points = tuple(dict(zip(names, combo)) for combo in itertools.product(*clean.values()))
    return Grid(axes=clean, points=points)


@dataclass
class SweepResult:
    """Values of a sweep, in the order of its points.

    Attributes
    ----------
    points : list of dict
    values : dict of str -> ndarray
        One array per output of the function, shape ``(n_points, ...)``; a function that
        returns a number or an array has the single key ``"value"``. Complex numbers are
        stored as ``[re, im]`` pairs (a trailing axis of length 2). Failed points are NaN.
    failed : ndarray of bool
    errors : list of dict
        ``{"index", "point", "error"}`` of every failed point.
    shape : tuple or None
        The grid's shape when the points came from :func:`grid`.
    computed : int
        Points evaluated by this call (the others came from the store).
    seconds : float
        Wall time of this call.
    store : Path or None
        Folder holding the chunks.
    """

    points: list
    values: dict
    failed: np.ndarray
    errors: list
    shape: tuple | None = None
    computed: int = 0
    seconds: float = 0.0
    store: Path | None = None

    def __getitem__(self, key: str) -> np.ndarray:
        """The values of output ``key``, reshaped to the grid's shape if there is one."""
        if key not in self.values:
            raise KeyError(f"no output {key!r}; the function returned {sorted(self.values)}")
        v = self.values[key]
        return v.reshape(self.shape + v.shape[1:]) if self.shape is not None else v


def _function_identity(fn: Callable) -> dict:
    """What a stored sweep is keyed on besides its points: the function's name and source."""
    ident = {"function": f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', repr(fn))}"}
    try:
        ident["source"] = inspect.getsource(fn)
    except (OSError, TypeError):
        ident["source"] = None
    return ident


def _run_chunk(payload: bytes, indices: list, points: list, kwargs: dict) -> list:
    """Evaluate one chunk (in a worker): ``[index, value, None]`` or ``[index, None, error]``."""
    import cloudpickle
    fn = cloudpickle.loads(payload)
    out = []
    for i, pt in zip(indices, points):
        try:
            out.append([i, to_jsonable(_as_outputs(fn(**pt, **kwargs))), None])
        except Exception as exc:                     # reported with the point, never dropped
            out.append([i, None, f"{type(exc).__name__}: {exc}"])
    return out


def _as_outputs(value) -> dict:
    """The function's value as ``{output name: float array}``; a ValueError for anything that
    is not a number, an array of numbers, or a dict of them (None, text, objects)."""
    outputs = dict(value) if isinstance(value, Mapping) else {"value": value}
    if not outputs:
        raise ValueError("the function returned an empty dict: no outputs")
    for key, v in outputs.items():
        try:
            arr = np.asarray(v, dtype=np.float64)
        except (TypeError, ValueError):
            arr = None
        if v is None or isinstance(v, (str, bytes)) or arr is None:
            raise ValueError(f"the function returned {v!r} for output {key!r}: not a number or "
                             "an array of numbers (return a number, an array, or a dict of "
                             "them)")
        outputs[key] = arr
    return outputs


class _Store:
    """Chunks of one sweep on disk: ``chunk-<first>-<last>.json`` with their outputs."""

    def __init__(self, folder: Path | None):
        self.folder = folder

    def load(self) -> tuple[dict, dict]:
        """The stored points: ``(done, failed)``, each index -> (value, error). A point that
        failed in one chunk and succeeded in a later rerun counts as done; ``failed`` holds
        the points that never succeeded (a new run retries them)."""
        done, failed = {}, {}
        if self.folder is None or not self.folder.is_dir():
            return done, failed
        for path in sorted(self.folder.glob("chunk-*.json")):
            hint = ("delete it and run the sweep again (only that chunk's points are "
                    "recomputed)")
            try:
                data = json.loads(path.read_text("utf-8"))
                rows = data["rows"]
            except (json.JSONDecodeError, KeyError, TypeError) as exc:
                raise SweepError(f"stored chunk {path} is unreadable ({exc}); {hint}") from exc
            stored = data.get("digest")
            if stored is None:
                raise SweepError(f"stored chunk {path} has no digest (an older walkerlab wrote "
                                 f"it, or it was edited); {hint}")
            if canonical_sha256(rows) != stored:
                raise SweepError(f"stored chunk {path} does not match its digest (it was "
                                 f"edited or damaged); {hint}")
            for i, value, error in rows:
                (failed if error else done)[int(i)] = (value, error)
        for i in done:
            failed.pop(i, None)
        return done, failed

    def save(self, rows: list) -> None:
        if self.folder is None:
            return
        first, last = rows[0][0], rows[-1][0]
        write_json_atomic(self.folder / f"chunk-{first:07d}-{last:07d}.json",
                          {"rows": rows, "digest": canonical_sha256(rows)}, indent=None)


def _executor(executor, workers):
    """(submit, as_completed, close) for the requested executor."""
    if executor == "serial":
        return None
    if isinstance(executor, str) and executor != "processes" and "://" not in executor \
            and not executor.rpartition(":")[2].isdigit():
        raise ModelError(f"executor must be 'serial', 'processes', a distributed.Client or a "
                         f"scheduler address such as 'tcp://host:8786', not {executor!r}")
    if executor == "processes":
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed
        pool = ProcessPoolExecutor(max_workers=workers or os.cpu_count(),
                                   mp_context=multiprocessing.get_context("spawn"),
                                   initializer=_worker_start, initargs=(os.getpid(),))
        return pool.submit, as_completed, lambda: pool.shutdown(cancel_futures=True)
    try:
        import distributed
    except ImportError as exc:
        raise ModelError("a dask executor needs the 'distributed' package "
                         "(pip install distributed)") from exc
    if isinstance(executor, str):
        client = distributed.Client(executor)
        close = client.close
    elif isinstance(executor, distributed.Client):
        client, close = executor, (lambda: None)
    else:
        raise ModelError(f"executor must be 'serial', 'processes', a distributed.Client or a "
                         f"scheduler address, not {executor!r}")

    def submit(*args):
        return client.submit(*args, pure=False)
    return submit, distributed.as_completed, close


def sweep(fn: Callable[..., Any], points, *, kwargs: Mapping | None = None,
          executor="processes", workers: int | None = None, chunk_size: int | None = None,
          store: str | os.PathLike | None = None, name: str | None = None,
          inputs: Mapping | None = None, on_error: str = "raise",
          progress: bool | str | Callable = True) -> SweepResult:
    """Evaluate ``fn(**point, **kwargs)`` at every point.

    Parameters
    ----------
    fn : callable
        Returns a number, an array (fixed shape) or a dict of them. It must be deterministic
        for the stored results and the executors to agree.
    points : Grid or sequence of dict
        The points; their values must be JSON-serialisable numbers (or lists of them).
    kwargs : dict, optional
        Fixed keyword arguments for every call (JSON-serialisable if ``store`` is used).
    executor : "serial", "processes", distributed.Client or str
        Where chunks run (see the module docstring); a string other than the two names is a
        dask scheduler address.
    workers : int, optional
        Processes for ``executor="processes"`` (default: the number of CPUs).
    chunk_size : int, optional
        Points per task (default: about 64 chunks in all). Larger chunks amortise start-up and
        transfer costs; smaller ones balance load and lose less to an interruption.
    store : path, optional
        Folder under which the sweep keeps its chunks, in ``<name>-<digest>/``; the digest
        covers ``name``, the function's name and source, the points, ``kwargs`` and
        ``inputs`` — pass in ``inputs`` anything else the results depend on (a model version,
        a data file's hash). Without ``store`` nothing is kept.
    name : str, optional
        Name of the study (default: the function's name).
    inputs : dict, optional
        Extra cache-key entries (see ``store``).
    on_error : "raise" or "record"
        "raise": after all chunks have run, raise :class:`SweepError` listing the failing
        points (the rest is stored and attached as ``error.result``). "record": return
        them NaN-valued, with ``failed`` and ``errors`` set.
    progress : bool, "all" or callable
        Progress lines (chunks and points done, elapsed and remaining time).

    Returns
    -------
    SweepResult

    Raises
    ------
    SweepError
        Some points failed (``on_error="raise"``), or every point failed.
    ModelError
        Bad arguments (no points, unknown executor, unknown ``on_error``, a ``chunk_size``
        or ``workers`` that is not a positive integer).

    Notes
    -----
    A function value that is not a number, an array of numbers or a dict of them (``None``,
    text) makes that point a failed one, with the reason. Failed points are stored with their
    error and run again by the next call with the same ``store``; a point's outputs may
    differ in their keys (an output a point does not return is NaN there). Each stored chunk
    carries a SHA-256 digest of its rows; a chunk that does not match it (edited or damaged)
    raises :class:`SweepError` naming the file.

    With ``executor="processes"`` the workers are started with ``spawn``: they import the
    calling script's main module, so a script (not a notebook) must call :func:`sweep`
    under ``if __name__ == "__main__":``. A worker ends when the process that started it
    is gone.
    """
    if on_error not in ("raise", "record"):
        raise ModelError(f"on_error must be 'raise' or 'record', not {on_error!r}")
    for label, value in (("chunk_size", chunk_size), ("workers", workers)):
        if value is not None and not is_count(value):
            raise ModelError(f"{label} must be None (automatic) or an integer >= 1, got "
                             f"{value!r}")
    shape = points.shape if isinstance(points, Grid) else None
    raw = list(points.points if isinstance(points, Grid) else points)
    if not raw:
        raise ModelError("sweep() got no points")
    bad = next((p for p in raw if not isinstance(p, Mapping)), None)
    if bad is not None:
        raise ModelError(f"each point must be a dict of argument name -> value, not {bad!r} "
                         "(use grid(...) or a list of dicts)")
    pts = [dict(p) for p in raw]
    kwargs = dict(kwargs or {})
    name = name or getattr(fn, "__name__", "sweep")
    folder = None
    if store is not None:
        key = dict(_function_identity(fn), points=pts, kwargs=kwargs, inputs=dict(inputs or {}))
        folder = Path(store) / f"{name}-{digest(name, key)}"
        folder.mkdir(parents=True, exist_ok=True)
        write_json_atomic(folder / "manifest.json",
                          to_jsonable(dict(name=name, n_points=len(pts), **key)))
    st = _Store(folder)
    report = Progress(f"sweep {name}", progress)
    done, retry = st.load()
    todo = [i for i in range(len(pts)) if i not in done]
    n = len(pts)
    size = chunk_size or max(1, math.ceil(n / 64))
    chunks = [todo[k:k + size] for k in range(0, len(todo), size)]
    import cloudpickle
    payload = cloudpickle.dumps(fn)
    runner = _executor(executor, workers) if chunks else None
    # on workers, the first point runs alone: numba's on-disk cache (``cache=True``) is then
    # compiled and written by one process, not by all of them at once (concurrent writes
    # into one cache are a known cause of crashes in compiled code)
    waves = ([chunks] if runner is None else
             [[chunks[0][:1]], [c for c in [chunks[0][1:]] + chunks[1:] if c]])
    waves = [w for w in waves if w]
    n_chunks = sum(len(w) for w in waves)
    finished = 0
    pace = {"since": 0.0, "points": 0}        # the rate of the current wave, for the estimate

    def record(rows):
        nonlocal finished
        st.save(rows)
        for i, value, error in rows:
            done[int(i)] = (value, error)
        finished += 1
        pace["points"] += len(rows)
        el = report.elapsed()
        left = (el - pace["since"]) / pace["points"] * (n - len(done))
        report(f"{finished}/{n_chunks} chunks, {len(done)}/{n} points, "
               f"{sum(1 for v in done.values() if v[1])} failed, about {left:.0f} s left",
               force=finished == n_chunks)

    if len(done) or retry:
        again = f"; {len(retry)} that failed before run again" if retry else ""
        report(f"{len(done)} of {n} points read from {folder}{again}", force=True)
    if runner is None:
        for idx in chunks:
            record(_run_chunk(payload, idx, [pts[i] for i in idx], kwargs))
    else:
        submit, as_completed, close = runner
        try:
            for wave in waves:
                pace.update(since=report.elapsed(), points=0)
                futures = {submit(_run_chunk, payload, idx, [pts[i] for i in idx], kwargs): idx
                           for idx in wave}
                for fut in as_completed(futures):
                    try:
                        rows = fut.result()
                    except Exception as exc:      # not a point's error: those are in the rows
                        _keep_finished(futures, record, done)
                        if not _is_worker_loss(exc):
                            raise
                        raise _worker_failure(exc, futures[fut], done, len(todo), pts, shape,
                                              folder, name) from exc
                    record(rows)
        finally:
            close()
    result = _assemble(pts, done, shape, folder)
    result.computed = len(todo)
    result.seconds = report.elapsed()
    if result.errors and (on_error == "raise" or result.failed.all()):
        lines = "\n".join(f"  point {e['index']} {e['point']}: {e['error']}"
                          for e in result.errors[:5])
        more = f"\n  ... and {len(result.errors) - 5} more" if len(result.errors) > 5 else ""
        where = f"; the finished points are stored in {folder}" if folder else ""
        raise SweepError(f"{len(result.errors)} of {n} points of sweep {name!r} failed:\n"
                         f"{lines}{more}\nFix the function or the points, or pass "
                         f"on_error='record' to get the others with these as NaN{where}",
                         result)
    return result


def _worker_start(parent: int) -> None:
    """Set up a worker process: faulthandler (a crash of compiled code prints its Python
    stack), and a watchdog thread that ends the worker when its parent is gone (a killed
    sweep would otherwise leave workers behind, waiting for tasks that never come)."""
    import threading
    import time

    faulthandler.enable()

    def watch():
        while os.getppid() == parent:
            time.sleep(0.5)
        os._exit(1)

    threading.Thread(target=watch, name="walkerlab-parent-watch", daemon=True).start()


def _keep_finished(futures: dict, record: Callable, done: dict) -> None:
    """After a chunk's task failed: record (and store) every chunk that finished meanwhile
    and has not been recorded, and cancel the rest, so that nothing computed is lost."""
    for fut, idx in futures.items():
        if idx[0] in done or not fut.done() or fut.cancelled():
            fut.cancel()
        elif fut.exception() is None:
            record(fut.result())


def _is_worker_loss(exc: BaseException) -> bool:
    """Whether a chunk's task failed because its worker was lost (a crash in compiled code,
    a killed process or dask worker) rather than by an error in the sweep's own code."""
    from concurrent.futures import BrokenExecutor, CancelledError
    return (isinstance(exc, (BrokenExecutor, CancelledError))
            or type(exc).__name__ == "KilledWorker")       # distributed's, without importing it


def _worker_failure(exc, idx, done, n_todo, pts, shape, folder, name) -> SweepError:
    """The error for a sweep whose worker pool failed, first reported for chunk ``idx``
    (a broken pool fails every pending chunk, so that one need not be the culprit), with
    the finished points and the others marked as not run."""
    partial = dict(done)
    for i in range(len(pts)):
        partial.setdefault(i, (None, "not run: a worker process of the sweep failed"))
    where = (f"; they are stored in {folder}, so running the sweep again computes only the "
             "rest" if folder else "; pass store=... to keep finished chunks for a rerun "
             "(they are in this error's result)")
    result = _assemble(pts, partial, shape, folder)
    result.computed = n_todo - (len(pts) - len(done))
    return SweepError(f"the worker pool of sweep {name!r} failed (first reported for points "
                      f"{idx[0]}-{idx[-1]}: {type(exc).__name__}: {exc}); {len(done)} of "
                      f"{len(pts)} points had finished{where}. If no point had started and "
                      "this runs from a script, call the sweep under "
                      "`if __name__ == \"__main__\":` (worker processes import the "
                      "script), or use executor='serial'", result)


def _assemble(pts, done, shape, folder) -> SweepResult:
    n = len(pts)
    failed = np.array([done[i][1] is not None for i in range(n)])
    errors = [dict(index=i, point=pts[i], error=done[i][1]) for i in range(n) if failed[i]]
    values = {}
    good = [i for i in range(n) if not failed[i]]
    # every output any point returned, in the order they first appear; NaN where a point
    # did not return it
    keys = list(dict.fromkeys(k for i in good for k in done[i][0]))
    for k in keys:
        first = next(i for i in good if k in done[i][0])
        template = np.asarray(done[first][0][k], dtype=float)
        arr = np.full((n,) + template.shape, np.nan)
        for i in good:
            if k not in done[i][0]:
                continue
            v = np.asarray(done[i][0][k], dtype=float)
            if v.shape != template.shape:
                raise SweepError(f"output {k!r} has shape {v.shape} at point {i} "
                                 f"{pts[i]} but {template.shape} at point {first}; "
                                 "a sweep function must return the same shapes everywhere")
            arr[i] = v
        values[k] = arr
    return SweepResult(points=pts, values=values, failed=failed, errors=errors, shape=shape,
                       store=folder)
