"""``python -m walkerbook.studies [--prune]``: list the stored study results that no current
study reads (see :func:`walkerbook.studies.stale_results`), or delete them with ``--prune``.

``python -m walkerbook.studies --compute [--processes N] [name ...]``: compute every study
(or the named ones) whose result is not stored for the current code, ``N`` at a time (default
2), each in its own process (``python -m walkerbook.studies.<chapter> <name>``, its output in
``build/recompute/<name>.log``). Studies whose results others load run before them; the
ones with the longest path ahead of them (by the wall times of the last stored results)
start first. A failed study is
reported with its log, and the others go on."""

from __future__ import annotations

import argparse
import importlib
import json
import subprocess
import sys
import time
from pathlib import Path

from ..cache import CACHE_DIR
from ..paths import build_dir
from . import MODULES, PREFIXES, stale_results, stored_paths


def _plan(names=None) -> dict:
    """Study name -> (chapter module, upstream study names, expected seconds), for the
    studies not stored for the current code (or the named ones)."""
    plan = {}
    for module in MODULES:
        mod = importlib.import_module(f"{__package__}.{module}")
        for name, path in stored_paths(module).items():
            if (names and name not in names) or (not names and path.is_file()):
                continue
            fn = mod.STUDIES[name][0]
            upstream = (tuple(getattr(mod, "STUDY_UPSTREAM", {}).get(fn.__name__, ()))
                        + tuple(getattr(mod, "CHAPTER_UPSTREAM", ())))
            plan[name] = (module, upstream, _last_seconds(name))
    return plan


def _last_seconds(name: str) -> float:
    """Wall time of the newest stored result of study ``name`` (any key), else 60 s."""
    files = sorted(CACHE_DIR.glob(f"{name}-*.json"), key=lambda f: f.stat().st_mtime)
    for f in reversed(files):
        try:
            return float(json.loads(f.read_text("utf-8")).get("_seconds", 60.0))
        except (ValueError, OSError):
            continue
    return 60.0


def _critical_paths(plan: dict) -> dict:
    """Study name -> its expected seconds plus the longest chain of planned studies that
    wait for it."""
    after = {name: [n for n, (_, up, _) in plan.items() if name in up] for name in plan}
    found = {}

    def path(name):
        if name not in found:
            found[name] = plan[name][2] + max((path(n) for n in after[name]), default=0.0)
        return found[name]

    return {name: path(name) for name in plan}


def compute(names=None, processes: int = 2) -> int:
    """Compute the planned studies (see the module docstring); returns the number that
    failed."""
    plan = _plan(names)
    logs = build_dir() / "recompute"
    logs.mkdir(parents=True, exist_ok=True)
    waiting, running, failed = dict(plan), {}, []
    total = len(plan)
    priority = _critical_paths(plan)
    start = time.perf_counter()
    print(f"{total} studies to compute on {processes} processes", flush=True)
    while waiting or running:
        ready = sorted((n for n, (_, up, _) in waiting.items()
                        if not any(u in waiting or u in running for u in up)),
                       key=lambda n: -priority[n])
        while ready and len(running) < processes:
            name = ready.pop(0)
            module = waiting.pop(name)[0]
            log = open(logs / f"{name}.log", "w")
            proc = subprocess.Popen([sys.executable, "-m", f"{__package__}.{module}", name],
                                    stdout=log, stderr=subprocess.STDOUT)
            running[name] = (proc, log, time.perf_counter())
        for name, (proc, log, t0) in list(running.items()):
            if proc.poll() is None:
                continue
            log.close()
            del running[name]
            done = total - len(waiting) - len(running)
            ok = proc.returncode == 0
            if not ok:
                failed.append(name)
            print(f"[{done}/{total}, {time.perf_counter() - start:.0f} s] {name}: "
                  f"{'computed' if ok else 'FAILED'} in {time.perf_counter() - t0:.0f} s"
                  + ("" if ok else f" (see {logs / (name + '.log')})"), flush=True)
        time.sleep(1.0)
    if failed:
        print(f"failed: {', '.join(failed)}", flush=True)
    return len(failed)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--prune", action="store_true", help="delete them (default: list)")
    parser.add_argument("--compute", action="store_true",
                        help="compute the studies not stored for the current code")
    parser.add_argument("--processes", type=int, default=2, help="with --compute (default 2)")
    parser.add_argument("names", nargs="*", help="with --compute: only these studies")
    args = parser.parse_args(argv)
    if args.compute:
        known = {name for module in MODULES for name in stored_paths(module)}
        unknown = set(args.names) - known
        if unknown:
            parser.error(f"unknown studies {sorted(unknown)}; prefixes: "
                         f"{', '.join(sorted(set(PREFIXES.values())))}")
        return 1 if compute(args.names, args.processes) else 0
    stale = stale_results()
    for path in stale:
        if args.prune:
            path.unlink()
        print(f"{'deleted' if args.prune else 'stale'} {path.name}")
    if not stale:
        print("no stale study results")
    return 0


if __name__ == "__main__":
    sys.exit(main())
