"""walkerlab.sweep: same results serially, on local processes and on a dask cluster; resume
after an interruption; failing points reported with their parameters."""

import functools
import json

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.sweep import grid, sweep

#: a point index at which ``interrupting`` stops the run (module state, not part of the key)
INTERRUPT_AT = {"value": None}
CALLS = []


def logistic_lyapunov(r, x0, n=2000):
    """Lyapunov exponent and last iterate of the logistic map: cheap, chaotic (so any
    difference in floating-point evaluation would show), deterministic."""
    x, s = x0, 0.0
    for _ in range(n):
        s += np.log(abs(r * (1.0 - 2.0 * x)))
        x = r * x * (1.0 - x)
    return {"lyapunov": s / n, "last": x, "pair": np.array([x, 1.0 - x])}


def interrupting(r, x0):
    CALLS.append((r, x0))
    if INTERRUPT_AT["value"] is not None and len(CALLS) > INTERRUPT_AT["value"]:
        raise KeyboardInterrupt
    return r * x0


def dying_worker(a, marker):
    """Ends its worker process abruptly (as a segfault in compiled code would) at ``a = 5``
    while the file ``marker`` exists."""
    import os
    if a == 5 and os.path.exists(marker):
        os._exit(1)
    return a ** 2


def sometimes_failing(a):
    if a in (2, 5):
        raise ValueError(f"cannot evaluate at a={a}")
    return a ** 2


@functools.lru_cache(maxsize=None)
def _ball():
    return wl.models.bouncing_ball()


def ball_state(dv, orbit):
    """A real walkerlab computation inside a worker: the bouncing ball started near one of
    its period-1 orbits, after 3 s of impacts (the model is built once per worker)."""
    x0 = np.array(wl.models.period_one_orbits(0.12, 3.0 * np.pi, 0.5)[orbit])
    x0[1] += dv
    tr = wl.integrate(_ball(), x0, 3.0, save_steps=False)
    return {"x": tr.x, "impacts": len(tr.events)}


@pytest.fixture(scope="module")
def points():
    return grid(r=np.linspace(3.6, 3.99, 6), x0=[0.2, 0.3, 0.7])


@pytest.fixture(scope="module")
def serial(points):
    return sweep(logistic_lyapunov, points, executor="serial", progress=False)


def test_grid_order_and_shapes(points, serial):
    assert points.shape == (6, 3) and len(points) == 18
    assert points.points[1] == {"r": 3.6, "x0": 0.3}            # last axis fastest
    assert serial["lyapunov"].shape == (6, 3)
    assert serial["pair"].shape == (6, 3, 2)
    direct = logistic_lyapunov(3.99, 0.7)["lyapunov"]
    assert serial["lyapunov"][-1, -1] == direct
    assert serial.computed == 18 and not serial.failed.any()


def test_local_processes_give_identical_results(points, serial):
    res = sweep(logistic_lyapunov, points, executor="processes", workers=2, chunk_size=4,
                progress=False)
    for k in serial.values:
        assert np.array_equal(res.values[k], serial.values[k])


def test_dask_local_cluster_gives_identical_results(points, serial, tmp_path):
    dask = pytest.importorskip("dask")
    distributed = pytest.importorskip("distributed")
    with dask.config.set({"temporary-directory": str(tmp_path)}), \
            distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                     host="127.0.0.1", dashboard_address=None,
                                     silence_logs=40) as cluster, \
            distributed.Client(cluster) as client:
        res = sweep(logistic_lyapunov, points, executor=client, chunk_size=3, progress=False)
        # the scheduler address works as well (a cluster the user started elsewhere)
        res2 = sweep(logistic_lyapunov, points, executor=cluster.scheduler_address,
                     chunk_size=5, progress=False)
    for k in serial.values:
        assert np.array_equal(res.values[k], serial.values[k])
        assert np.array_equal(res2.values[k], serial.values[k])


def test_resume_after_interruption_recomputes_nothing_finished(tmp_path):
    pts = grid(r=[1.0, 2.0, 3.0, 4.0], x0=[0.5, 0.25, 0.125])
    CALLS.clear()
    INTERRUPT_AT["value"] = 7                      # stops inside the third chunk of 3
    with pytest.raises(KeyboardInterrupt):
        sweep(interrupting, pts, executor="serial", chunk_size=3, store=tmp_path,
              progress=False)
    assert len(CALLS) == 8
    (folder,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    assert len(list(folder.glob("chunk-*.json"))) == 2            # 6 points stored
    CALLS.clear()
    INTERRUPT_AT["value"] = None
    res = sweep(interrupting, pts, executor="serial", chunk_size=3, store=tmp_path,
                progress=False)
    assert res.computed == 6 and len(CALLS) == 6
    assert CALLS[0] == (3.0, 0.5)                                # the first unfinished point
    assert np.array_equal(res["value"], np.array([[r * x for x in (0.5, 0.25, 0.125)]
                                                  for r in (1.0, 2.0, 3.0, 4.0)]))
    CALLS.clear()
    again = sweep(interrupting, pts, executor="processes", store=tmp_path, progress=False)
    assert again.computed == 0 and np.array_equal(again["value"], res["value"])
    # a different function source or input is a different store
    other = sweep(interrupting, pts, executor="serial", store=tmp_path, inputs={"v": 2},
                  progress=False)
    assert other.computed == 12


def test_failing_points_are_reported_with_their_parameters(tmp_path):
    pts = [{"a": a} for a in range(8)]
    with pytest.raises(wl.SweepError) as info:
        sweep(sometimes_failing, pts, executor="serial", chunk_size=3, store=tmp_path,
              progress=False)
    msg = str(info.value)
    assert "2 of 8 points" in msg and "{'a': 2}" in msg and "cannot evaluate at a=5" in msg
    partial = info.value.result
    assert partial.failed.tolist() == [a in (2, 5) for a in range(8)]
    rec = sweep(sometimes_failing, pts, executor="serial", chunk_size=3, store=tmp_path,
                on_error="record", progress=False)
    assert rec.computed == 2                           # only the failed points run again
    assert np.isnan(rec["value"][2]) and rec["value"][3] == 9.0
    assert [e["index"] for e in rec.errors] == [2, 5]


def failing_while_marked(a, marker):
    import os
    if a == 1 and os.path.exists(marker):
        raise RuntimeError("the marker is there")
    return a + 0.5


def test_a_failed_point_is_run_again_and_its_success_replaces_the_failure(tmp_path):
    marker = tmp_path / "marker"
    marker.write_text("x")
    pts = [{"a": a} for a in range(3)]
    kw = dict(kwargs={"marker": str(marker)}, executor="serial", store=tmp_path / "s",
              progress=False)
    first = sweep(failing_while_marked, pts, on_error="record", **kw)
    assert first.failed.tolist() == [False, True, False]
    marker.unlink()
    second = sweep(failing_while_marked, pts, **kw)
    assert second.computed == 1 and not second.failed.any()
    assert second["value"].tolist() == [0.5, 1.5, 2.5]
    third = sweep(failing_while_marked, pts, **kw)     # the success is what is stored now
    assert third.computed == 0 and third["value"].tolist() == [0.5, 1.5, 2.5]


def later_keys(a):
    return {"x": a} if a < 2 else {"x": a, "y": 10.0 * a}


def returns_none(a):
    return None if a == 1 else a


def returns_text(a):
    return {"x": a, "label": "tall"} if a == 1 else {"x": a, "label": 0.0}


def test_outputs_that_first_appear_at_a_later_point_are_kept():
    res = sweep(later_keys, [{"a": a} for a in range(4)], executor="serial", progress=False)
    assert res["x"].tolist() == [0, 1, 2, 3]
    assert np.isnan(res["y"][:2]).all() and res["y"][2:].tolist() == [20.0, 30.0]


@pytest.mark.parametrize("fn, what", [(returns_none, "returned None for output 'value'"),
                                      (returns_text, "returned 'tall' for output 'label'")])
def test_a_value_that_is_not_a_number_is_a_failed_point(fn, what):
    res = sweep(fn, [{"a": a} for a in range(3)], executor="serial", on_error="record",
                progress=False)
    assert res.failed.any()
    assert what in res.errors[0]["error"] and "not a number" in res.errors[0]["error"]


def test_an_edited_chunk_is_refused_with_its_file_named(tmp_path):
    pts = [{"a": a} for a in range(3)]
    sweep(later_keys, pts, executor="serial", store=tmp_path, progress=False)
    (folder,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    chunk = next(folder.glob("chunk-*.json"))
    data = json.loads(chunk.read_text())
    data["rows"][0][1]["x"] = 7.0                      # an edited value, digest kept
    chunk.write_text(json.dumps(data))
    with pytest.raises(wl.SweepError, match=r"does not match its digest.*delete it") as info:
        sweep(later_keys, pts, executor="serial", store=tmp_path, progress=False)
    assert str(chunk) in str(info.value)
    chunk.write_text(json.dumps({"rows": data["rows"]}))          # no digest at all
    with pytest.raises(wl.SweepError, match="has no digest"):
        sweep(later_keys, pts, executor="serial", store=tmp_path, progress=False)


@pytest.mark.parametrize("option", [dict(chunk_size=0), dict(chunk_size=-1),
                                    dict(chunk_size=2.5), dict(workers=0)])
def test_chunk_size_and_workers_must_be_positive_integers(option):
    with pytest.raises(wl.ModelError, match="must be None .automatic. or an integer >= 1"):
        sweep(later_keys, [{"a": 1}], executor="serial", **option)


ORPHAN_SCRIPT = """
import sys, time
from walkerlab.sweep import sweep

def slow(a):
    time.sleep(60)
    return a

if __name__ == "__main__":
    sweep(slow, [{"a": a} for a in range(4)], executor="processes", workers=2,
          progress=False)
"""


def test_workers_end_when_the_sweep_process_is_killed(tmp_path):
    import os
    import signal
    import subprocess
    import sys
    import time

    import psutil
    script = tmp_path / "orphan.py"
    script.write_text(ORPHAN_SCRIPT)
    parent = subprocess.Popen([sys.executable, str(script)], cwd=tmp_path)
    try:
        deadline = time.monotonic() + 60
        workers = []
        while time.monotonic() < deadline and len(workers) < 1:
            time.sleep(0.5)
            workers = [c for c in psutil.Process(parent.pid).children(recursive=True)
                       if "spawn_main" in " ".join(c.cmdline())]
        assert workers, "no worker process started"
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait()
        gone, alive = psutil.wait_procs(workers, timeout=15)
        assert not alive, f"workers left running: {[p.pid for p in alive]}"
    finally:
        for proc in psutil.Process().children(recursive=True):
            proc.kill()


def test_a_corrupt_chunk_says_what_to_do(tmp_path):
    pts = [{"a": a} for a in range(4)]
    sweep(sometimes_failing, [{"a": 0}, {"a": 1}], executor="serial", store=tmp_path,
          progress=False)
    (folder,) = [p for p in tmp_path.iterdir() if p.is_dir()]
    chunk = next(folder.glob("chunk-*.json"))
    chunk.write_text("{not json")
    with pytest.raises(wl.SweepError, match="delete it"):
        sweep(sometimes_failing, [{"a": 0}, {"a": 1}], executor="serial", store=tmp_path,
              progress=False)
    assert json.loads((folder / "manifest.json").read_text())["n_points"] == 2
    with pytest.raises(wl.ModelError, match="dict"):
        sweep(sometimes_failing, [0, 1], executor="serial")
    with pytest.raises(wl.ModelError, match="executor"):
        sweep(sometimes_failing, pts, executor="threads")
    with pytest.raises(wl.ModelError, match="on_error"):
        sweep(sometimes_failing, pts, on_error="ignore")


def test_a_model_runs_in_worker_processes():
    pts = grid(dv=[-0.02, 0.0, 0.03], orbit=[0, 1])
    serial = sweep(ball_state, pts, executor="serial", progress=False)
    par = sweep(ball_state, pts, executor="processes", workers=2, chunk_size=1, progress=False)
    assert np.all(serial["impacts"] > 3)
    assert np.array_equal(serial["x"], par["x"])
    assert np.array_equal(serial["impacts"], par["impacts"])


def test_a_dead_worker_loses_no_finished_chunk(tmp_path):
    marker = tmp_path / "die"
    marker.write_text("")
    pts, kw = grid(a=list(range(6))), {"marker": str(marker)}
    with pytest.raises(wl.SweepError, match=r"worker pool of sweep 'dying_worker' failed \(first "
                       r"reported for points 5-5: BrokenProcessPool") as err:
        sweep(dying_worker, pts, kwargs=kw, executor="processes", workers=1, chunk_size=1,
              store=tmp_path / "store", progress=False)
    part = err.value.result
    assert part.failed[5] and "not run" in part.errors[-1]["error"] and part.computed == 5
    finished = np.flatnonzero(~part.failed)
    assert len(finished) == 5 and np.array_equal(part["value"][finished], finished ** 2)
    marker.unlink()
    again = sweep(dying_worker, pts, kwargs=kw, executor="processes", workers=1, chunk_size=1,
                  store=tmp_path / "store", progress=False)
    assert again.computed == 1 and np.array_equal(again["value"], np.arange(6) ** 2)


class _FakeFuture:
    """A finished, failed, cancelled or pending task, as the executors' futures report it."""

    def __init__(self, rows=None, error=None, pending=False):
        self.rows, self.error, self.pending, self.was_cancelled = rows, error, pending, False

    def done(self):
        return not self.pending

    def cancelled(self):
        return self.was_cancelled

    def cancel(self):
        self.was_cancelled = self.pending
        return self.was_cancelled

    def exception(self):
        return self.error

    def result(self):
        return self.rows


def test_after_a_lost_worker_every_finished_chunk_is_kept_once_and_the_rest_cancelled():
    from concurrent.futures.process import BrokenProcessPool
    from walkerlab.sweep import _is_worker_loss, _keep_finished
    recorded, done = [], {0: (1.0, None)}
    futures = {_FakeFuture([[0, 1.0, None]]): [0],             # recorded already
               _FakeFuture([[1, 2.0, None]]): [1],             # finished meanwhile
               _FakeFuture(error=BrokenProcessPool("died")): [2],
               _FakeFuture(pending=True): [3]}
    _keep_finished(futures, lambda rows: recorded.append(rows), done)
    assert recorded == [[[1, 2.0, None]]]
    assert [f.cancelled() for f in futures] == [False, False, False, True]
    assert _is_worker_loss(BrokenProcessPool("died")) and not _is_worker_loss(ValueError())


class _LazyFuture:
    """A task that runs when its result is asked for, logging when it was submitted and
    when its result was taken."""

    def __init__(self, log, fn, args):
        self.log, self.fn, self.args = log, fn, args
        log.append(("submit", args[1]))

    def result(self):
        self.log.append(("result", self.args[1]))
        return self.fn(*self.args)


def test_on_workers_the_first_point_runs_alone_before_the_rest_are_submitted(monkeypatch):
    import walkerlab.sweep as sweep_module
    log = []
    monkeypatch.setattr(sweep_module, "_executor", lambda executor, workers: (
        lambda fn, *args: _LazyFuture(log, fn, args), lambda futures: list(futures),
        lambda: None))
    res = sweep(sometimes_failing, [{"a": a} for a in (1, 3, 4, 6, 7)], chunk_size=2,
                progress=False)
    assert log[:3] == [("submit", [0]), ("result", [0]), ("submit", [1])]
    assert [entry for entry in log if entry[0] == "submit"] == [
        ("submit", [0]), ("submit", [1]), ("submit", [2, 3]), ("submit", [4])]
    assert np.array_equal(res["value"], [1, 9, 16, 36, 49])
