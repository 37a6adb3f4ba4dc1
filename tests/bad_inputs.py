"""A catalogue of bad inputs and failure scenarios, as a new user would try them.

Each :class:`Try` is one call that must not succeed: it names the error it must raise (a
:mod:`walkerlab.errors` class, or Python's ``TypeError`` for an argument that does not
exist) and a pattern its message must contain, the part that tells the user what to change.
``tests/test_bad_inputs.py`` runs every try in-process; ``benchmarks/bad_input_tally.py``
runs each in a fresh process under a time limit and counts the outcomes (typed and clear /
typed but misleading / untyped / silent / hang), the figures of issue #29's closing note.

Models are built inside the calls, so that importing this module costs nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

import walkerlab as wl
from walkerlab import errors as E


@dataclass(frozen=True)
class Try:
    """One bad input: ``call()`` must raise ``error`` with ``match`` (a regex) in its message."""

    name: str
    call: Callable[[], object]
    error: type
    match: str


def _walker():
    return wl.models.simplest_walker()


def _ball(**kw):
    return wl.models.bouncing_ball(**kw)


def _gait():
    th, dth = wl.models.GARCIA_FIXED_POINT_0009
    return [th, dth, 2 * th, (1 - math.cos(2 * th)) * dth]


def _integrate(**kw):
    return wl.integrate(_walker(), kw.pop("x0", _gait()), kw.pop("t", 1.0), **kw)


def _stride():
    return wl.PoincareMap(_walker(), "heelstrike")


def _logistic(p0=2.8):
    return wl.DiscreteMap(lambda z, p: p[0] * z * (1 - z), 1, {"mu": p0})


def _continue(settings=None, algorithm=None, **kw):
    return wl.continuation(_logistic(), [0.6], "mu", algorithm or wl.PseudoArclength(ds=0.02),
                           settings or wl.ContinuationSettings(bounds=(2.0, 3.3),
                                                               progress=False), **kw)


def _square(x):
    return x * x


def _none(x):
    return None


def _text(x):
    return "tall"


def _sweep(fn=_square, **kw):
    return wl.sweep.sweep(fn, [{"x": 1.0}, {"x": 2.0}], executor="serial", progress=False, **kw)


TRIES = [
    # ---- the initial state -------------------------------------------------------------
    Try("state: NaN in an array", lambda: _integrate(x0=[np.nan, 0, 0, 0]),
        E.ModelError, "not finite"),
    Try("state: NaN in a dict", lambda: _integrate(x0={"theta": np.nan}),
        E.ModelError, r"not finite.*theta"),
    Try("state: inf in a dict", lambda: _integrate(x0={"theta": np.inf}),
        E.ModelError, "not finite"),
    Try("state: too short", lambda: _integrate(x0=[0.1, 0.2]),
        E.ModelError, "has 4 states"),
    Try("state: unknown name", lambda: _integrate(x0={"knee": 0.1}),
        E.ModelError, "knee"),
    Try("state: text", lambda: _integrate(x0=["a", "b", "c", "d"]),
        E.ModelError, "state.*numbers"),
    # ---- the time span -----------------------------------------------------------------
    Try("time: end before start", lambda: _integrate(t=(1.0, 0.0)),
        E.ModelError, "t_span"),
    Try("time: NaN end", lambda: _integrate(t=np.nan), E.ModelError, "t_span"),
    Try("time: zero length", lambda: _integrate(t=0.0), E.ModelError, "t_span"),
    Try("t_eval: outside the span", lambda: _integrate(t_eval=[0.5, 2.0]),
        E.ModelError, "t_eval"),
    Try("t_eval: decreasing", lambda: _integrate(t_eval=[0.5, 0.2]),
        E.ModelError, "t_eval"),
    Try("t_eval: NaN", lambda: _integrate(t_eval=[np.nan]), E.ModelError, "t_eval"),
    # ---- the integrator options ----------------------------------------------------------
    Try("option: unknown name", lambda: _integrate(rtoll=1e-8), TypeError,
        "unknown integrator options"),
    Try("option: unknown method", lambda: _integrate(method="rk4"), E.ModelError,
        "method must be 'dop853' or 'dp5'"),
    Try("option: rtol zero", lambda: _integrate(rtol=0.0), E.ModelError, "rtol and atol"),
    Try("option: rtol NaN", lambda: _integrate(rtol=np.nan), E.ModelError, "rtol and atol"),
    Try("option: atol negative", lambda: _integrate(atol=-1e-9), E.ModelError,
        "rtol and atol"),
    Try("option: rtol below the float resolution", lambda: _integrate(rtol=1e-20),
        E.ModelError, "rtol"),
    Try("option: event_tol negative", lambda: _integrate(event_tol=-1e-3), E.ModelError,
        "event_tol"),
    Try("option: event_tol NaN", lambda: _integrate(event_tol=np.nan), E.ModelError,
        "event_tol"),
    Try("option: time_tol negative", lambda: _integrate(time_tol=-1.0), E.ModelError,
        "time_tol"),
    Try("option: simultaneous_tol NaN", lambda: _integrate(simultaneous_tol=np.nan),
        E.ModelError, "simultaneous_tol"),
    Try("option: samples zero", lambda: _integrate(samples=0), E.ModelError, "samples"),
    Try("option: samples fractional", lambda: _integrate(samples=2.5), E.ModelError,
        "samples"),
    Try("option: max_step zero", lambda: _integrate(max_step=0.0), E.ModelError, "max_step"),
    Try("option: max_step NaN", lambda: _integrate(max_step=np.nan), E.ModelError,
        "max_step"),
    Try("option: first_step negative", lambda: _integrate(first_step=-0.1), E.ModelError,
        "first_step"),
    Try("option: first_step NaN", lambda: _integrate(first_step=np.nan), E.ModelError,
        "first_step"),
    Try("option: max_steps zero", lambda: _integrate(max_steps=0), E.ModelError, "max_steps"),
    Try("option: max_steps fractional", lambda: _integrate(max_steps=10.5), E.ModelError,
        "max_steps"),
    Try("option: zeno_count zero", lambda: _integrate(zeno_count=0), E.ModelError,
        "zeno_count"),
    Try("option: terminal unknown event", lambda: _integrate(terminal="kneestrike"),
        E.ModelError, "kneestrike"),
    Try("option: terminal count zero", lambda: _integrate(terminal={"heelstrike": 0}),
        E.ModelError, "heelstrike"),
    Try("option: param_sensitivity unknown", lambda: _integrate(param_sensitivity=("mass",)),
        E.ModelError, "mass"),
    Try("option: tangent of the wrong shape", lambda: _integrate(tangent=np.eye(3)),
        E.ModelError, "tangent"),
    Try("option: tangent NaN", lambda: _integrate(tangent=np.full((4, 1), np.nan)),
        E.ModelError, "tangent"),
    # ---- parameters and discrete states ------------------------------------------------
    Try("p: unknown name", lambda: _integrate(p={"slope": 0.01}), E.ModelError, "slope"),
    Try("p: NaN", lambda: _integrate(p={"gamma": np.nan}), E.ModelError, "not finite"),
    Try("p: too short", lambda: _integrate(p=[0.01, 0.02]), E.ModelError, "parameters"),
    Try("s0: unknown name", lambda: _integrate(s0={"stance": 1}), E.ModelError, "stance"),
    Try("blank: unknown event", lambda: _integrate(blank={"kneestrike": 0.1}), E.ModelError,
        "kneestrike"),
    Try("blank: negative time", lambda: _integrate(blank={"heelstrike": -0.1}), E.ModelError,
        "blank"),
    Try("blank: a bool, not a time", lambda: _integrate(blank={"heelstrike": True}),
        E.ModelError, "must be a time"),
    # ---- failures inside a run -------------------------------------------------------------
    Try("run: overflowing vector field", lambda: _integrate(x0=[0.0, 1e300, 0.0, 0.0],
                                                            max_steps=10),
        E.IntegrationError, "not finite|NaN|overflow"),
    Try("run: step budget", lambda: _integrate(t=100.0, max_steps=5), E.MaxStepsError,
        "max_steps"),
    Try("run: event budget", lambda: _integrate(t=100.0, max_events=2), E.EventError,
        "max_events"),
    # ---- models --------------------------------------------------------------------------
    Try("ball: negative restitution", lambda: _ball(r=-0.5), E.ModelError, "restitution"),
    Try("ball: restitution above one", lambda: _ball(r=1.5), E.ModelError, "restitution"),
    Try("ball: negative amplitude", lambda: _ball(a=-0.1), E.ModelError, "amplitude"),
    Try("ball: zero frequency", lambda: _ball(omega=0.0), E.ModelError, "omega"),
    Try("ball: orbits with a = 0", lambda: wl.models.period_one_orbits(0.0, 3 * math.pi, 0.5),
        E.ModelError, "amplitude"),
    Try("ball: orbits with omega = 0", lambda: wl.models.period_one_orbits(0.1, 0.0, 0.5),
        E.ModelError, "omega"),
    Try("ball: orbits with r = -1", lambda: wl.models.period_one_orbits(0.1, 3 * math.pi, -1.0),
        E.ModelError, "restitution"),
    Try("simplest walker: NaN slope", lambda: wl.models.simplest_walker(gamma=np.nan),
        E.ModelError, "gamma"),
    Try("2D walker: negative thigh mass", lambda: wl.walkers.walker_2d(m_thigh=-1.0),
        E.ModelError, "m_thigh.*> 0"),
    Try("2D walker: a map given a zero shank mass",
        lambda: wl.walkers.stride_map(wl.walkers.walker_2d(), p={"m_shank": 0.0}),
        E.ModelError, "m_shank.*> 0"),
    Try("2D walker: zero thigh length", lambda: wl.walkers.walker_2d(thigh_length=0.0),
        E.ModelError, "thigh_length.*> 0"),
    Try("2D walker: negative hip damping", lambda: wl.walkers.walker_2d(c_hip=-0.1),
        E.ModelError, "c_hip.*>= 0"),
    Try("2D walker: unknown parameter", lambda: wl.walkers.walker_2d(k_ankle=10.0),
        E.ModelError, "k_ankle"),
    # ---- maps and orbits -----------------------------------------------------------------
    Try("map: unknown section event", lambda: wl.PoincareMap(_walker(), "toestrike"),
        E.ModelError, "toestrike"),
    Try("map: free index out of range", lambda: wl.PoincareMap(_walker(), "heelstrike",
                                                               free=[0, 7]),
        E.ModelError, "free"),
    Try("map: free coordinate twice", lambda: wl.PoincareMap(_walker(), "heelstrike",
                                                             free=[0, 0]),
        E.ModelError, "free"),
    Try("map: period zero", lambda: wl.PoincareMap(_walker(), "heelstrike", period=0),
        E.ModelError, "period"),
    Try("map: t_max negative", lambda: wl.PoincareMap(_walker(), "heelstrike", t_max=-1.0),
        E.ModelError, "t_max"),
    Try("orbit: guess of the wrong size", lambda: wl.find_periodic_orbit(_stride(), [0.2, 0.1]),
        E.ModelError, "coordinates"),
    Try("orbit: NaN guess", lambda: wl.find_periodic_orbit(_stride(), [np.nan] * 4),
        E.ModelError, "not finite"),
    Try("orbit: tol zero", lambda: wl.find_periodic_orbit(_stride(), _gait(), tol=0.0),
        E.ModelError, "tol"),
    Try("orbit: unknown method", lambda: wl.find_periodic_orbit(_stride(), _gait(),
                                                               method="secant"),
        E.ModelError, "method"),
    Try("orbit: a guess that falls", lambda: wl.find_periodic_orbit(_stride(),
                                                                   [0.2, -0.9, 0.4, 0.5]),
        E.ConvergenceError, "does not return to the section.*event 'fall'"),
    Try("map: a stride that falls", lambda: _stride().evaluate([0.2, 0.5, 0.4, 0.0]),
        E.MotionEndedError, r"ended at t = 1\.56.* event 'fall' \(the hip reaches the slope"),
    Try("iterated map: n = 0", lambda: wl.iterated_map(_stride(), 0), E.ModelError,
        "n .*must be an integer >= 1"),
    # ---- continuation ---------------------------------------------------------------------
    Try("continuation: ds zero", lambda: wl.PseudoArclength(ds=0.0), E.ModelError, "ds"),
    Try("continuation: bounds exclude the start",
        lambda: _continue(wl.ContinuationSettings(bounds=(3.0, 3.3), progress=False)),
        E.ModelError, "outside the bounds"),
    Try("continuation: unknown parameter", lambda: wl.continuation(_logistic(), [0.6], "nu"),
        E.ModelError, "nu"),
    Try("continuation: direction 2", lambda: _continue(direction=2), E.ModelError,
        "direction"),
    Try("continuation: stop_at not detected",
        lambda: wl.ContinuationSettings(detect=("fold",), stop_at=("flip",)),
        E.ModelError, "stop_at"),
    # ---- sweeps ----------------------------------------------------------------------------
    Try("sweep: negative chunk size", lambda: _sweep(chunk_size=-1), E.ModelError,
        "chunk_size"),
    Try("sweep: zero workers", lambda: wl.sweep.sweep(_square, [{"x": 1.0}], executor="processes",
                                                workers=0, progress=False),
        E.ModelError, "workers"),
    Try("sweep: no points", lambda: wl.sweep.sweep(_square, [], executor="serial"), E.ModelError,
        "no points"),
    Try("sweep: a point that is not a dict", lambda: wl.sweep.sweep(_square, [1.0, 2.0],
                                                              executor="serial"),
        E.ModelError, "dict"),
    Try("sweep: a function returning None", lambda: _sweep(_none), E.SweepError, "None"),
    Try("sweep: a function returning text", lambda: _sweep(_text), E.SweepError,
        "not a number"),
    Try("sweep: unknown on_error", lambda: _sweep(on_error="ignore"), E.ModelError,
        "on_error"),
]
