"""Cold-start breakdown: where a new process on an empty numba cache spends its compile time.

A subprocess with an empty ``NUMBA_CACHE_DIR`` (and build folder) imports walkerlab and runs
its first integration (the simplest walker, one stride); numba's ``numba:compile`` events
are recorded with their start and end times. Compilations nest (compiling a function
compiles the functions it calls that are not yet compiled), so each compiled function is
reported with its *own* time: its event's duration minus the durations of the compilations
nested inside it. The table lists the functions by own time, largest first; their sum is
the process's whole compile time. For the integrator core it also reports numba's own
time per compiler pass (type inference, inlining of its ``inline='always'`` helpers,
lowering to LLVM), with the compilations nested inside each pass included. It is the
measurement behind issue #28's cold-start goal (a new process ready in 30 s): which compiled
pieces would have to shrink or go.

Run:  .venv/bin/python benchmarks/bench_cold_start.py [--top 15] [--out build/benchmarks]
Writes ``cold_start.json`` and prints a table.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

#: what the subprocess runs: the first integration, with numba's compile events recorded
CHILD = r"""
import json, sys, time
from numba.core import event
spans, stack = [], []

class Recorder(event.Listener):
    def on_start(self, ev):
        d = ev.data.get("dispatcher")
        fn = getattr(d, "py_func", None)
        name = f"{fn.__module__}.{fn.__qualname__}" if fn is not None else repr(d)
        stack.append((time.perf_counter(), name))

    def on_end(self, ev):
        t0, name = stack.pop()
        spans.append(dict(name=name, start=t0, end=time.perf_counter(), depth=len(stack)))

event.register("numba:compile", Recorder())
t0 = time.perf_counter()
import numpy as np
import walkerlab as wl
t_import = time.perf_counter() - t0
th, dth = wl.models.GARCIA_FIXED_POINT_0009
x0 = np.array([th, dth, 2 * th, (1 - np.cos(2 * th)) * dth])
wl.integrate(wl.models.simplest_walker(), x0, 10.0, terminal={"heelstrike": 1})
total = time.perf_counter() - t0
from walkerlab.hybrid.engine import loop
passes = {}
for sig in loop.integrate_core.signatures:
    for pipeline in loop.integrate_core.get_metadata(sig).get("pipeline_times", {}).values():
        for name, t in pipeline.items():
            passes[name] = passes.get(name, 0.0) + t.run
json.dump(dict(total=total, import_s=t_import, spans=spans, core_passes=passes), sys.stdout)
"""


def own_times(spans: list[dict]) -> dict[str, float]:
    """Each compiled function's own compile time (s): its span minus the spans nested
    directly inside it (one level deeper, within its start and end)."""
    own: dict[str, float] = {}
    for s in spans:
        inner = sum(c["end"] - c["start"] for c in spans
                    if c["depth"] == s["depth"] + 1 and s["start"] <= c["start"]
                    and c["end"] <= s["end"])
        own[s["name"]] = own.get(s["name"], 0.0) + (s["end"] - s["start"]) - inner
    return own


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--top", type=int, default=15, help="functions listed (default 15)")
    ap.add_argument("--out", default=str(REPO / "build" / "benchmarks"))
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory(prefix="walkerlab-cold-") as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=str(Path(tmp) / "numba-cache"),
                   WALKERLAB_BUILD_DIR=str(Path(tmp) / "build"), WALKERLAB_COMPILE_NOTICE="0")
        t0 = time.perf_counter()
        run = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True,
                             text=True)
        wall = time.perf_counter() - t0
    if run.returncode:
        print(run.stderr, file=sys.stderr)
        return 1
    child = json.loads(run.stdout)
    own = own_times(child["spans"])
    compile_s = sum(own.values())
    rows = sorted(own.items(), key=lambda kv: -kv[1])
    out = dict(cpus=os.cpu_count(), python=platform.python_version(), process_wall_s=wall,
               import_and_first_call_s=child["total"], import_s=child["import_s"],
               compile_s=compile_s, functions=len(own),
               measured=time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
               own_seconds=[dict(function=k, seconds=v) for k, v in rows],
               integrate_core_passes=dict(sorted(child["core_passes"].items(),
                                                 key=lambda kv: -kv[1])))
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / "cold_start.json").write_text(json.dumps(out, indent=1))
    print(f"new process on an empty cache: {wall:.1f} s wall; import and first integration "
          f"{child['total']:.1f} s, of which numba compiling {compile_s:.1f} s over "
          f"{len(own)} functions")
    for name, sec in rows[:args.top]:
        print(f"  {sec:7.2f} s  {100 * sec / compile_s:5.1f} %  {name}")
    print("integrate_core's compiler passes (nested compilations of its callees included):")
    for name, sec in list(out["integrate_core_passes"].items())[:5]:
        print(f"  {sec:7.2f} s  {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
