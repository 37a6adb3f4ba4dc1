"""Bifurcation-diagram benchmark: chapter 1's Fig 3.8 computed from scratch, timed, and its
bifurcation points compared with the stored study results.

The diagram is the three studies the chapter draws it from (thesis Fig 3.8; chapter 1,
"The bifurcation diagram in slope" and "Period doubling"):

- ``paper1-symmetric-branches``: the default 2D walker's symmetric gaits, up and down in
  slope from the reference gait (fold I, pitchfork II and the folds near it);
- ``paper1-limping-branch``: the limping gaits switched onto at pitchfork II, both ways;
- ``paper1-period-doubling``: the knee-500 walker's limping gait, its flip III, the period-2
  branch and flip IV (the default walker's limping branch has no flip).

"From scratch" means no stored study result is read; compiled code comes from numba's
cache (the cold start is benchmarked separately). With ``--processes 2`` the three studies
run side by side in worker processes (each study's branches depend on each other; the
studies do not). Every located bifurcation is compared with the same one in the stored
results (``data/cache``), which the previous corrector computed: the largest difference in
slope is reported, and the run fails if one exceeds ``--tolerance``.

With ``--reference-src DIR`` the same diagram is first computed by another source tree
(e.g. a worktree of an older commit: ``DIR/src`` is put first on the workers' path, with a
build folder of its own), in the same run, and both timings are kept: the ratio of the two
is the speed-up, measured side by side.

Run:  .venv/bin/python benchmarks/bench_diagram.py [--processes 2] [--tolerance 1e-6]
                                                    [--reference-src DIR] [--out DIR]
Writes ``diagram.json`` (default in ``build/benchmarks``; the performance page reads
``data/benchmarks/diagram.json``) and prints a table.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

#: the studies of the diagram, in the order they are started
STUDIES = ("paper1-symmetric-branches", "paper1-limping-branch", "paper1-period-doubling")


def _run(name: str) -> tuple[str, float, dict]:
    """Compute one study from scratch (its stored result is not read); (name, s, result)."""
    from walkerbook.studies import ch01_transitions as ch
    fn, kwargs = ch.STUDIES[name]
    t0 = time.perf_counter()
    out = fn(**kwargs)
    return name, time.perf_counter() - t0, out


def _bifurcations(name: str, result: dict) -> list[tuple[str, str, float]]:
    """(where, kind, slope) of every located bifurcation of a study's result."""
    found = []

    def branch(where, rec):
        for b in rec.get("bifurcations", []):
            found.append((where, b["kind"], float(b["parameter"])))

    if name == "paper1-symmetric-branches":
        for side in ("up", "down"):
            branch(side, result[side])
    elif name == "paper1-limping-branch":
        for k, rec in enumerate(result.get("branches", [])):
            branch(f"limping {k}", rec)
    else:
        found.append(("limping", "flip III", float(result["flip"]["gamma"])))
        if result["flip_IV"].get("found"):
            found.append(("period 2", "flip IV", float(result["flip_IV"]["gamma"])))
    return found


def _stored(name: str) -> dict:
    """The stored result of a study (the reference path), without checking its key."""
    files = sorted((REPO / "data" / "cache").glob(f"{name}-*.json"))
    files = [f for f in files if f.stem.count("-") == name.count("-") + 1]
    if len(files) != 1:
        raise SystemExit(f"expected one stored result of {name}, found {len(files)}: run "
                         "`python -m walkerbook.studies --prune` first")
    return json.loads(files[0].read_text())


def _compare(name: str, new: dict, old: dict) -> dict:
    a, b = _bifurcations(name, old), _bifurcations(name, new)
    same = len(a) == len(b) and all(x[:2] == y[:2] for x, y in zip(a, b))
    diff = max((abs(x[2] - y[2]) for x, y in zip(a, b)), default=0.0) if same else float("inf")
    return dict(stored=a, computed=b, same_list=same, largest_slope_difference=diff,
                stored_seconds=old.get("_seconds"))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--tolerance", type=float, default=1e-6)
    ap.add_argument("--out", default=str(REPO / "build" / "benchmarks"))
    ap.add_argument("--reference-src", default=None,
                    help="another checkout whose src/ computes the diagram first, for the ratio")
    args = ap.parse_args(argv)
    os.environ.setdefault("PYTHONHASHSEED", "0")
    reference = _reference(args) if args.reference_src else None
    t0 = time.perf_counter()
    if args.processes > 1:
        with ProcessPoolExecutor(args.processes) as pool:
            runs = list(pool.map(_run, STUDIES))
    else:
        runs = [_run(name) for name in STUDIES]
    wall = time.perf_counter() - t0
    rows = []
    for name, seconds, result in runs:
        rows.append(dict(study=name, seconds=seconds, **_compare(name, result, _stored(name))))
    ok = all(r["same_list"] and r["largest_slope_difference"] <= args.tolerance for r in rows)
    out = dict(cpus=os.cpu_count(), python=platform.python_version(),
               processes=args.processes, wall_seconds=wall,
               summed_seconds=sum(r["seconds"] for r in rows),
               stored_summed_seconds=sum(r["stored_seconds"] or 0.0 for r in rows),
               tolerance=args.tolerance, agree=ok, studies=rows,
               measured=datetime.date.today().isoformat(), reference=reference)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / "diagram.json").write_text(json.dumps(out, indent=1))
    for r in rows:
        print(f"{r['study']:28s} {r['seconds']:7.1f} s (stored: {r['stored_seconds'] or 0:7.1f} s); "
              f"{len(r['computed'])} bifurcations, "
              + ("same list, largest slope difference "
                 f"{r['largest_slope_difference']:.1e}" if r["same_list"] else
                 f"DIFFERENT lists: stored {r['stored']}, computed {r['computed']}"))
    print(f"whole diagram: {wall:.1f} s wall on {args.processes} process(es), "
          f"{out['summed_seconds']:.1f} s summed; stored results took "
          f"{out['stored_summed_seconds']:.1f} s summed")
    if reference:
        print(f"reference tree {reference['src']}: {reference['wall_seconds']:.1f} s wall, "
              f"{reference['summed_seconds']:.1f} s summed; speed-up "
              f"{reference['wall_seconds'] / wall:.1f}x in wall time")
    return 0 if ok else 1


def _reference(args) -> dict:
    """Run this benchmark with another source tree in a subprocess; its timings."""
    src = Path(args.reference_src).resolve()
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, PYTHONPATH=str(src / "src"),
                   WALKERLAB_BUILD_DIR=str(src / "build"),
                   NUMBA_CACHE_DIR=str(src / "build" / "numba-cache"))
        subprocess.run([sys.executable, __file__, "--processes", str(args.processes),
                        "--tolerance", str(args.tolerance), "--out", tmp], env=env, check=False)
        out = json.loads((Path(tmp) / "diagram.json").read_text())
    commit = subprocess.run(["git", "-C", str(src), "rev-parse", "--short", "HEAD"],
                            capture_output=True, text=True).stdout.strip() or None
    return dict(src=str(src), commit=commit, wall_seconds=out["wall_seconds"],
                summed_seconds=out["summed_seconds"], agree=out["agree"],
                studies={r["study"]: r["seconds"] for r in out["studies"]})


if __name__ == "__main__":
    sys.exit(main())
