"""Tally of bad inputs and of a random fuzz: the figures of issue #29's closing note.

1. Every try of ``tests/bad_inputs.py`` in a fresh process under a time limit, classified as
   *clear* (the documented error type, with the message saying what to change), *misleading*
   (a walkerlab error, or Python's TypeError, of another type or with another message),
   *untyped* (any other exception), *silent* (no error at all) or *hang* (over the limit).
2. A seeded random fuzz of the bouncing ball and the simplest walker (``--fuzz`` parameter
   sets, each value in its plausible range three times in four and anything else
   otherwise, each set used for up to five calls: build each model, integrate the ball,
   evaluate the walker's stride map, and the ball's closed-form orbits), counting results, walkerlab errors, untyped errors,
   non-finite values in a returned result, and the slowest call.

Run:  .venv/bin/python benchmarks/bad_input_tally.py [--fuzz 400] [--timeout 120]
Writes ``bad_inputs.json`` (to ``--out``, default ``build/benchmarks``) and prints the counts.
The fuzz of the test suite (``tests/test_fuzz.py``, hypothesis) runs longer with
``WALKERLAB_FUZZ_EXAMPLES=2000 pytest tests/test_fuzz.py``.
"""

from __future__ import annotations

import argparse
import collections
import faulthandler
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]

ONE_TRY = """
import json, re, sys
sys.path.insert(0, {tests!r})
import bad_inputs
from walkerlab.errors import WalkerlabError
t = bad_inputs.TRIES[{index}]
try:
    t.call()
    out = dict(outcome="silent")
except Exception as exc:
    typed = isinstance(exc, (WalkerlabError, TypeError))
    clear = isinstance(exc, t.error) and re.search(t.match, str(exc)) is not None
    out = dict(outcome="clear" if clear else "misleading" if typed else "untyped",
               error=type(exc).__name__, message=str(exc)[:300])
print(json.dumps(out))
"""


def tally_tries(timeout: float) -> list:
    """Every catalogued try in its own process: a list of dicts (name, outcome, ...)."""
    sys.path.insert(0, str(REPO / "tests"))
    import bad_inputs
    env = dict(os.environ, WALKERLAB_COMPILE_NOTICE="0")
    rows = []
    for index, attempt in enumerate(bad_inputs.TRIES):
        code = ONE_TRY.format(tests=str(REPO / "tests"), index=index)
        start = time.monotonic()
        try:
            run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                 timeout=timeout, env=env, cwd=REPO)
            lines = run.stdout.strip().splitlines()
            row = json.loads(lines[-1]) if run.returncode == 0 and lines else dict(
                outcome="untyped", error=f"exit {run.returncode}", message=run.stderr[-300:])
        except subprocess.TimeoutExpired:
            row = dict(outcome="hang")
        row.update(name=attempt.name, seconds=round(time.monotonic() - start, 2))
        rows.append(row)
        print(f"{row['outcome']:10s} {attempt.name}", flush=True)
    return rows


def fuzz(count: int, seed: int = 29) -> dict:
    """The seeded random fuzz (in this process; faulthandler ends it if a call hangs)."""
    import walkerlab as wl
    rng = np.random.default_rng(seed)
    def value(low, high):
        """A value in the plausible range (low, high) three times in four, else anything."""
        if rng.uniform() < 0.75:
            return float(rng.uniform(low, high))
        return float(rng.choice([rng.normal(0, 10), rng.uniform(-2, 2), 0.0, -1.0, math.nan,
                                 math.inf, -math.inf, 10.0 ** rng.uniform(-300, 300)]))
    counts = collections.Counter()
    untyped, slowest = [], 0.0

    def call(label, fn):
        nonlocal slowest
        start = time.monotonic()
        faulthandler.dump_traceback_later(300, exit=True)
        try:
            value = fn()
        except (wl.WalkerlabError, TypeError):
            counts["walkerlab error"] += 1
            value = None
        except Exception as exc:                              # what the fuzz looks for
            counts["untyped error"] += 1
            untyped.append(f"{label}: {type(exc).__name__}: {exc}")
            value = None
        else:
            if isinstance(value, wl.HybridSystem):
                arrays = []
            elif isinstance(value, list):
                arrays = [np.asarray(v, dtype=float) for v in value]
            else:
                arrays = [np.asarray(getattr(value, "x", value), dtype=float)]
            finite = all(np.isfinite(v).all() for v in arrays)
            counts["result" if finite else "non-finite result"] += 1
        finally:
            faulthandler.cancel_dump_traceback_later()
            slowest = max(slowest, time.monotonic() - start)
        return value

    for _ in range(count):
        a, omega, r, g = value(0.0, 0.5), value(1.0, 30.0), value(0.0, 1.0), value(1.0, 20.0)
        ball = call("bouncing_ball", lambda: wl.models.bouncing_ball(a=a, omega=omega, r=r, g=g))
        if ball is not None:
            x0 = [value(0.0, 1.0), value(-5.0, 5.0), rng.uniform(-3, 3)]
            call("ball integrate", lambda: wl.integrate(ball, x0, 2.0, max_steps=20_000,
                                                        max_events=2_000, save_steps=False))
        call("period_one_orbits", lambda: wl.models.period_one_orbits(a, omega, r, g))
        gamma = value(-0.05, 0.05)
        walker = call("simplest_walker", lambda: wl.models.simplest_walker(gamma=gamma))
        if walker is not None:
            z = rng.uniform(-3, 3, 4)
            call("stride", lambda: wl.PoincareMap(walker, "heelstrike", t_max=20.0)
                 .evaluate(z).image)
    return dict(parameter_sets=count, calls=sum(counts.values()), counts=dict(counts),
                untyped=untyped[:20], slowest_call_s=round(slowest, 3))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fuzz", type=int, default=400, help="random parameter sets")
    parser.add_argument("--timeout", type=float, default=120.0, help="seconds per try")
    parser.add_argument("--no-tries", action="store_true", help="the fuzz only")
    parser.add_argument("--out", type=Path, default=REPO / "build" / "benchmarks")
    args = parser.parse_args(argv)
    rows = [] if args.no_tries else tally_tries(args.timeout)
    tries = dict(collections.Counter(r["outcome"] for r in rows))
    print("tries:", tries)
    fz = fuzz(args.fuzz)
    print("fuzz:", json.dumps(fz, indent=1))
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "bad_inputs.json").write_text(json.dumps(dict(tries=tries, rows=rows, fuzz=fz),
                                                         indent=1))
    print(f"wrote {args.out / 'bad_inputs.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
