"""Property-based fuzz of the model factories and the integrator options (hypothesis).

Every call either returns a result or raises a :class:`walkerlab.WalkerlabError` (or Python's
``TypeError`` for an argument of the wrong kind), within a time budget; a returned
trajectory holds no NaN. The examples are derandomised (the same ones on every run, so CI is
deterministic) and few enough for CI; ``WALKERLAB_FUZZ_EXAMPLES=2000`` runs a longer fuzz
with fresh random examples (see the README).
"""

import math
import os
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import walkerlab as wl

EXAMPLES = int(os.environ.get("WALKERLAB_FUZZ_EXAMPLES", "60"))
FUZZ = settings(max_examples=EXAMPLES, derandomize="WALKERLAB_FUZZ_EXAMPLES" not in os.environ,
                deadline=None, database=None,
                suppress_health_check=[HealthCheck.too_slow])
#: the longest any one fuzzed call may take (s): nothing hangs
BUDGET = 20.0

#: every float, the awkward ones included
ANY_FLOAT = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                      st.floats(-1e3, 1e3), st.sampled_from([0.0, -0.0, 1e-300, -1e-300]))
SMALL = st.floats(-5.0, 5.0, allow_nan=False)


def _outcome(call):
    """Run ``call``; return ``("ok", value)`` or ``("error", exception)``, failing the test
    for an exception of any other kind or a call over the budget."""
    start = time.monotonic()
    try:
        value = call()
        kind = "ok"
    except (wl.WalkerlabError, TypeError) as exc:
        value, kind = exc, "error"
    elapsed = time.monotonic() - start
    assert elapsed < BUDGET, f"took {elapsed:.1f} s"
    return kind, value


def _finite_trajectory(tr):
    for name in ("x", "steps_x", "x_eval"):
        arr = np.asarray(getattr(tr, name))
        assert np.isfinite(arr).all(), f"{name} holds non-finite values"


@FUZZ
@given(a=ANY_FLOAT, omega=ANY_FLOAT, r=ANY_FLOAT, g=ANY_FLOAT, y=SMALL, v=SMALL, t=SMALL)
def test_the_bouncing_ball_with_any_parameters(a, omega, r, g, y, v, t):
    kind, ball = _outcome(lambda: wl.models.bouncing_ball(a=a, omega=omega, r=r, g=g))
    if kind == "error":
        assert isinstance(ball, wl.ModelError)
        return
    kind, tr = _outcome(lambda: wl.integrate(ball, [y, v, t], 2.0, max_steps=20_000,
                                             max_events=2_000))
    if kind == "ok":
        _finite_trajectory(tr)
    kind, orbits = _outcome(lambda: wl.models.period_one_orbits(a, omega, r, g))
    if kind == "ok":
        assert all(np.isfinite(o).all() for o in orbits)


@FUZZ
@given(gamma=ANY_FLOAT, state=st.lists(SMALL, min_size=4, max_size=4))
def test_the_simplest_walker_stride_from_any_state(gamma, state):
    kind, walker = _outcome(lambda: wl.models.simplest_walker(gamma=gamma))
    if kind == "error":
        return
    stride = wl.PoincareMap(walker, "heelstrike", t_max=20.0)
    kind, ev = _outcome(lambda: stride.evaluate(state, jacobian=True))
    if kind == "ok":
        assert np.isfinite(ev.image).all() and np.isfinite(ev.jacobian).all()


OPTIONS = st.fixed_dictionaries({}, optional={
    "rtol": ANY_FLOAT, "atol": ANY_FLOAT, "max_step": ANY_FLOAT, "first_step": ANY_FLOAT,
    "event_tol": ANY_FLOAT, "time_tol": ANY_FLOAT, "simultaneous_tol": ANY_FLOAT,
    "zeno_dt": ANY_FLOAT,
    "samples": st.one_of(st.integers(-3, 12), ANY_FLOAT),
    "max_steps": st.one_of(st.integers(-3, 5000), ANY_FLOAT),
    "max_events": st.integers(-3, 100), "zeno_count": st.integers(-3, 100),
    "method": st.sampled_from(["dp5", "dop853", "rk4", ""]),
    "detect_extrema": st.booleans(), "stm": st.booleans(),
})


@FUZZ
@given(options=OPTIONS, t_end=ANY_FLOAT)
def test_the_integrator_with_any_options(options, t_end):
    walker = wl.models.simplest_walker()
    th, dth = wl.models.GARCIA_FIXED_POINT_0009
    x0 = [th, dth, 2 * th, (1 - math.cos(2 * th)) * dth]
    kind, tr = _outcome(lambda: wl.integrate(walker, x0, t_end, **options))
    if kind == "ok":
        _finite_trajectory(tr)
        if tr.stm is not None:
            assert np.isfinite(tr.stm).all()


#: a walker's parameters: invalid values, and values within a factor of ten of its own (its
#: stride with a thigh 1e64 m long takes 20 s: slow, not hung, and no use to fuzz in CI)
WALKER_VALUES = st.one_of(st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -1.0, 1e-300]),
                          st.floats(0.01, 10.0))
WALKER_PARAMETERS = st.fixed_dictionaries({}, optional={
    name: WALKER_VALUES
    for name in ("m_thigh", "m_shank", "m_torso", "I_thigh_y", "thigh_length", "k_knee",
                 "c_knee", "k_ground", "c_ground", "c_hip", "g", "gamma")})


@settings(FUZZ, max_examples=min(EXAMPLES, 12))
@given(parameters=WALKER_PARAMETERS)
def test_the_2d_walker_stride_with_any_parameters(parameters):
    from walkerlab.walkers import load_gait, stride_map, walker_2d
    kind, walker = _outcome(lambda: walker_2d(**parameters))
    if kind == "error":
        assert isinstance(walker, wl.ModelError)
        return
    gait = load_gait("2d_symmetric")
    half = stride_map(walker, symmetric=True, reference=np.array(gait.x))
    kind, ev = _outcome(lambda: half.evaluate(np.array(gait.x)[half.free]))
    if kind == "ok":
        assert np.isfinite(ev.image).all()
