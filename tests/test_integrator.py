"""The hybrid integrator: accuracy, sensitivities, event location (the torture tests),
typed failures, determinism."""

import math
import time

import numpy as np
import pytest

import walkerlab as wl
from walkerlab import kernels as K

# ---- small models for the event tests ---------------------------------------------------


@K.rhs_kernel
def _osc_rhs(x, s, p, out):             # harmonic oscillator x'' = -x
    out[0] = x[1]
    out[1] = -x[0]


@K.events_kernel
def _no_events(x, s, p, out):
    out[:] = 0.0


@K.reset_kernel
def _identity_reset(i, x, s, p, xo, so):
    xo[:] = x
    so[:] = s


OSC = wl.HybridSystem("oscillator", ("x", "v"), {}, [], _osc_rhs, _no_events, _identity_reset)


@K.rhs_kernel
def _drift_rhs(x, s, p, out):           # x' = 1: the integrator takes enormous steps
    out[0] = 1.0


@K.events_kernel
def _narrow_dip(x, s, p, out):          # negative only on (1 - 1e-3, 1 + 1e-3)
    out[0] = (x[0] - 1.0) ** 2 - 1e-6


@K.reset_kernel
def _count_reset(i, x, s, p, xo, so):
    xo[:] = x
    so[0] = s[0] + 1


DIP = wl.HybridSystem("narrow_dip", ("x",), {}, [wl.Event("dip", -1)], _drift_rhs, _narrow_dip,
                      _count_reset, discrete={"count": 0})


@K.rhs_kernel
def _ballistic_rhs(x, s, p, out):       # x'' = -1
    out[0] = x[1]
    out[1] = -1.0


@K.events_kernel
def _height(x, s, p, out):              # event 0 and 1: the same guard x = p0
    out[0] = x[0] - p[0]
    out[1] = x[0] - p[0]


@K.reset_kernel
def _stop_or_count(i, x, s, p, xo, so):
    xo[:] = x
    so[:] = s
    so[i] += 1
    if i == 0 and p[1] > 0.0:           # optionally, event 0 pushes x back below the guard
        xo[0] = p[0] - 1e-3


TWIN = wl.HybridSystem("twin_guards", ("x", "v"), {"level": 0.0, "push": 0.0},
                       [wl.Event("first", +1), wl.Event("second", +1)], _ballistic_rhs,
                       _height, _stop_or_count, discrete={"n0": 0, "n1": 0})


@K.rhs_kernel
def _soft_ground_rhs(x, s, p, out):     # falls freely in the air, a stiff spring in contact
    out[0] = x[1]
    out[1] = -1e4 * x[0] if s[0] == 1 else -1.0


@K.events_kernel
def _scaled_contact(x, s, p, out):      # touchdown in the air, on the height; liftoff in
    out[0] = x[0] if s[0] == 0 else np.nan                # contact, on the height scaled
    out[1] = p[0] * x[0] if s[0] == 1 else np.nan         # by p0


@K.reset_kernel
def _toggle_contact(i, x, s, p, xo, so):
    xo[:] = x
    so[0] = 1 - s[0]


# a contact whose liftoff guard (scaled by ``scale``) can stay within event_tol of zero:
# dropped from height 1/2, the mass lands at t = 1 with speed 1 and lifts off pi/100 later
SOFT_GROUND = wl.HybridSystem("soft_ground", ("x", "v"), {"scale": 1.0},
                              [wl.Event("touchdown", -1), wl.Event("liftoff", +1)],
                              _soft_ground_rhs, _scaled_contact, _toggle_contact,
                              discrete={"contact": 0})


@K.rhs_kernel
def _rising_rhs(x, s, p, out):          # a constant upward acceleration p0; x2 drifts at 1/s
    out[0] = x[1]
    out[1] = p[0]
    out[2] = 1.0


@K.events_kernel
def _rounded_height(x, s, p, out):      # the height through terms that cancel exactly in
    y = ((x[0] + x[2]) + p[1] * x[2]) - (1.0 + p[1]) * x[2]   # exact arithmetic: its
    out[0] = y if s[0] == 0 else np.nan                     # rounding error varies with x2,
    out[1] = x[1] if s[0] == 1 and p[2] > 0 else np.nan     # as a walker's foot height does
    out[2] = y if s[0] != 0 else np.nan


@K.reset_kernel
def _contact_phase(i, x, s, p, xo, so):  # touchdown: compressing (1); rebound: 2; liftoff: air
    xo[:] = x
    so[0] = 1 if i == 0 else (2 if i == 1 else 0)


# a foot point that dips into the ground along a parabola and comes out again, with a
# height whose rounding error is about 1e-16 m and changes from one evaluation to the next;
# with ``rebound`` > 0 the turn from compression to rebound is an event too (as in a walker)
ROUNDED_DIP = wl.HybridSystem("rounded_dip", ("x", "v", "drift"),
                              {"accel": 100.0, "lever": 2.7, "rebound": 0.0},
                              [wl.Event("touchdown", -1), wl.Event("rebound", +1),
                               wl.Event("liftoff", +1)],
                              _rising_rhs, _rounded_height, _contact_phase,
                              discrete={"contact": 0})


@K.rhs_kernel
def _blowup_rhs(x, s, p, out):          # x' = x^2: x(t) = 1/(1 - t) from x(0) = 1
    out[0] = x[0] * x[0]


BLOWUP = wl.HybridSystem("blowup", ("x",), {}, [], _blowup_rhs, _no_events, _identity_reset)


# ---- smooth accuracy --------------------------------------------------------------------

@pytest.mark.parametrize("method, rtol, err", [("dp5", 1e-10, 1e-8), ("dop853", 1e-12, 1e-10)])
def test_smooth_accuracy_and_dense_output(method, rtol, err):
    te = np.linspace(0, 20, 57)
    tr = wl.integrate(OSC, [1.0, 0.0], 20.0, method=method, rtol=rtol, atol=rtol * 1e-2,
                      t_eval=te)
    assert abs(tr.x[0] - math.cos(20.0)) < err
    assert np.max(np.abs(tr.x_eval[:, 0] - np.cos(te))) < 10 * err
    assert tr.status == "end" and tr.t == 20.0


def test_every_output_time_is_returned_when_an_event_ends_the_run_within_rounding():
    """A run to the time of an event, as an earlier run's log gives it: the event is located
    within rounding of t_end (here 1 ulp before it), and the output time t_end itself used to be
    dropped silently. It coincides with the event, so it gets the state before the reset."""
    block = wl.models.stick_slip_oscillator()
    tight = {"rtol": 1e-12, "atol": 1e-14}
    x0 = [0.014841928423711851, 0.2, -0.3 * 9.81 / 1e5]
    t_end = wl.integrate(block, x0, 1.0, options=tight).events[0].t
    te = np.linspace(0.0, t_end, 101)
    tr = wl.integrate(block, x0, t_end, t_eval=te, options=tight)
    event = tr.events[0]
    assert 0.0 <= t_end - event.t <= 10 * np.spacing(t_end)     # the case this test is for
    assert tr.x_eval.shape == (101, 3) and np.array_equal(tr.t_eval, te)
    assert np.array_equal(tr.s_eval[-1], event.s_before)
    assert np.allclose(tr.x_eval[-1], event.x_before, rtol=0, atol=1e-15)


def test_results_are_bit_identical_across_runs(garcia, garcia_orbit):
    a = wl.integrate(garcia, garcia_orbit.z, 40.0, stm=True, param_sensitivity=["gamma"])
    b = wl.integrate(garcia, garcia_orbit.z, 40.0, stm=True, param_sensitivity=["gamma"])
    assert np.array_equal(a.x, b.x) and np.array_equal(a.stm, b.stm)
    assert np.array_equal(a.events.t, b.events.t)
    assert np.array_equal(a.param_sensitivity, b.param_sensitivity)


# ---- sensitivities ---------------------------------------------------------------------

def _fd_flow(system, x0, T, p=None, d=1e-7):
    cols = []
    for j in range(len(x0)):
        e = np.zeros(len(x0))
        e[j] = d
        cols.append((wl.integrate(system, x0 + e, T, p=p).x
                     - wl.integrate(system, x0 - e, T, p=p).x) / (2 * d))
    return np.array(cols).T


@pytest.mark.parametrize("fixture", ["garcia", "garcia_fd"])
def test_stm_and_parameter_sensitivity_through_events_match_finite_differences(request, fixture,
                                                                              garcia):
    system = request.getfixturevalue(fixture)
    x0 = wl.integrate(garcia, [0.2, -0.2, 0.4, (1 - math.cos(0.4)) * -0.2], 0.5).x
    T = 8.0
    tr = wl.integrate(system, x0, T, stm=True, param_sensitivity=["gamma"])
    assert tr.events.sequence() == ["heelstrike", "heelstrike"]
    fd = _fd_flow(garcia, x0, T)
    assert np.max(np.abs(tr.stm - fd)) / np.max(np.abs(fd)) < 1e-7
    g, d = 0.009, 1e-7
    fdp = (wl.integrate(garcia, x0, T, p={"gamma": g + d}).x
           - wl.integrate(garcia, x0, T, p={"gamma": g - d}).x) / (2 * d)
    assert np.max(np.abs(tr.param_sensitivity[:, 0] - fdp)) / np.max(np.abs(fdp)) < 1e-7


def test_analytic_and_finite_difference_kernel_paths_agree(garcia, garcia_fd, garcia_orbit):
    a = wl.integrate(garcia, garcia_orbit.z, 12.0, stm=True, param_sensitivity=["gamma"])
    b = wl.integrate(garcia_fd, garcia_orbit.z, 12.0, stm=True, param_sensitivity=["gamma"])
    assert np.array_equal(a.x, b.x)                   # the state does not depend on the path
    assert np.max(np.abs(a.stm - b.stm)) / np.max(np.abs(a.stm)) < 1e-8
    assert np.max(np.abs(a.param_sensitivity - b.param_sensitivity)) < 1e-7 * np.max(
        np.abs(a.param_sensitivity))


# ---- event torture tests ---------------------------------------------------------------

def test_two_roots_inside_one_step_are_found():
    tr = wl.integrate(DIP, [0.0], 50.0, terminal="dip")
    assert tr.status == "terminal"
    assert abs(tr.t - (1.0 - 1e-3)) < 1e-12
    assert tr.stats["accepted"] < 15               # the roots lie inside one long step
    # the mechanism: with extremum detection off, plain sign checks miss the pair
    missed = wl.integrate(DIP, [0.0], 50.0, terminal="dip", detect_extrema=False)
    assert missed.status == "end" and len(missed.events) == 0


def test_guard_at_zero_after_reset_does_not_retrigger(ball, ball_orbits):
    x = ball_orbits[0]                              # starts exactly on the table (h = 0)
    tr = wl.integrate(ball, x, (0.0, 30 * 2 / 3 + 0.1))
    assert len(tr.events) == 30                     # one impact per forcing period
    assert np.all(np.diff(tr.events.t) > 0.6)       # no duplicate or spurious events
    assert np.allclose(np.diff(tr.events.t), 2 / 3, atol=1e-9)


def test_split_runs_see_the_events_of_the_unsplit_run(ball, ball_orbits):
    whole = wl.integrate(ball, ball_orbits[0], (0.0, 4.1))
    a = wl.integrate(ball, ball_orbits[0], (0.0, 2.0))   # ends exactly on an impact
    b = wl.integrate(ball, a.x, (2.0, 4.1), s0=a.s, armed=a.armed)
    assert len(a.events) + len(b.events) == len(whole.events)
    assert np.allclose(np.concatenate([a.events.t, b.events.t]), whole.events.t, atol=1e-12)


@pytest.mark.parametrize("scale", [1.0, 1e-12])
def test_a_guard_another_reset_made_defined_arms_at_any_depth(scale):
    """The liftoff guard becomes defined at the touchdown reset and, scaled by 1e-12, never
    gets event_tol (1e-10) below zero during the contact: it must still fire, and so must
    the touchdown that follows the next flight, whatever the scale."""
    tr = wl.integrate(SOFT_GROUND, [0.5, 0.0], 3.04, p={"scale": scale})
    assert tr.events.sequence() == ["touchdown", "liftoff", "touchdown"]
    assert np.allclose(tr.events.t, [1.0, 1.0 + math.pi / 100, 3.0 + math.pi / 100],
                       atol=1e-8)
    # after its own reset the liftoff guard is undefined (in the air) and no longer pending
    up = wl.integrate(SOFT_GROUND, [0.5, 0.0], 1.5, p={"scale": scale})
    assert up.events.sequence() == ["touchdown", "liftoff"] and list(up.armed) == [1, 0]


def test_a_pending_guard_is_carried_into_a_continued_run():
    p = {"scale": 1e-12}
    whole = wl.integrate(SOFT_GROUND, [0.5, 0.0], 1.5, p=p)
    a = wl.integrate(SOFT_GROUND, [0.5, 0.0], 1.5, p=p, terminal="touchdown")
    # the liftoff: armed, or pending and made so by the touchdown (code 3)
    assert a.events.sequence() == ["touchdown"] and a.armed[1] in (1, 3)
    b = wl.integrate(SOFT_GROUND, a.x, (a.t, 1.5), s0=a.s, p=p, armed=a.armed)
    assert b.events.sequence() == ["liftoff"]
    assert abs(b.events.t[0] - whole.events.t[1]) < 1e-12
    # by the default rule (disarmed until event_tol deep) the continued run misses it
    assert len(wl.integrate(SOFT_GROUND, a.x, (a.t, 1.5), s0=a.s, p=p).events) == 0
    with pytest.raises(wl.ModelError, match="arming codes"):
        wl.integrate(SOFT_GROUND, a.x, (a.t, 1.5), s0=a.s, p=p, armed=[0, 4])


def test_a_pending_guard_given_on_its_pre_crossing_side_is_armed_at_the_start():
    """Dropped from 1e-12 above the ground (within event_tol, 1e-10): by the default rule
    the touchdown is not armed and the mass falls through the ground; given as pending it
    lands at once, before the first step's end."""
    x0 = [1e-12, -1.0]
    assert len(wl.integrate(SOFT_GROUND, x0, 0.01).events) == 0
    tr = wl.integrate(SOFT_GROUND, x0, 0.01, armed=[2, 0])
    assert tr.events.sequence()[:1] == ["touchdown"] and abs(tr.events.t[0] - 1e-12) < 1e-15


def _rounded_dips():
    """Touchdown speed 1e-3 m/s from above, upward acceleration 100 m/s², deepest point
    3e-11 to 4e-10 m (below and above event_tol), at 100 values of the height's rounding
    pattern each; with the expected contact time 2 sqrt(2 a depth) / a."""
    a, v0 = 100.0, -1e-3
    for depth in (3e-11, 1e-10, 2e-10, 4e-10):
        for k in range(100):
            x0 = [v0 * v0 / (2 * a) - depth, v0, 0.3 + 0.0037 * k]
            yield x0, 2.0 * math.sqrt(2.0 * a * depth) / a


@pytest.mark.parametrize("rebound", [0.0, 1.0])
def test_a_pending_guard_reset_to_the_rounding_level_does_not_fire_on_its_noise(rebound):
    """Right after the touchdown the liftoff guard lies about 1e-16 from zero and moves
    deeper. Armed there, a crossing refined from that point could converge to a root of the
    rounding error 1e-15 s after the touchdown (the previous rule did so in 5 of these 400
    dips on the development machine, 2026-12-23). It must fire at the dip's real end,
    whether the dip is shallower than event_tol or not, and whether or not a rebound event
    (at which the guard is within event_tol and at rest) comes first; a run split at the
    touchdown must agree."""
    p = {"rebound": rebound}
    expected = ["touchdown", "rebound", "liftoff"] if rebound else ["touchdown", "liftoff"]
    for x0, contact in _rounded_dips():
        tr = wl.integrate(ROUNDED_DIP, x0, 0.01, p=p)
        assert tr.events.sequence() == expected, x0
        assert abs(tr.events.t[-1] - tr.events.t[0] - contact) < 1e-9, x0
    for x0, _ in list(_rounded_dips())[::50]:
        whole = wl.integrate(ROUNDED_DIP, x0, 0.01, p=p)
        a = wl.integrate(ROUNDED_DIP, x0, 0.01, p=p, terminal="touchdown")
        assert a.armed[2] == 3                   # pending (made so by the touchdown), not armed
        b = wl.integrate(ROUNDED_DIP, a.x, (a.t, 0.01), s0=a.s, p=p, armed=a.armed)
        assert b.events.sequence() == expected[1:]
        # the guard's rounding error (1e-16 m) over its rate (from 8e-5 m/s) leaves its root
        # defined to about 1e-12 s; a lost hold would fire about 1e-15 s after the start
        assert np.allclose(b.events.t, whole.events.t[1:], rtol=0, atol=1e-10)


def test_a_held_pending_guard_crossing_unseen_still_fires():
    """With detect_extrema off the excursion inside a sample sub-interval is not searched
    for. A liftoff guard held below zero after its touchdown that ends the first
    sub-interval past zero is then refined from the sub-interval's start, as the earlier
    rule did (it may land on the rounding error, as documented): the contact still ends.
    A reset that leaves the guard at zero or above it is not pending-armed; with extrema off
    its liftoff is not searched for, and the run stops with a ZenoError of kind "at_zero"
    (it used to lose the liftoff silently: the mass rose in contact mode). Touchdown speeds
    vary so that the touchdowns fall at various points of the steps; steps of at most 4e-5 s
    against a contact of 9e-6 s."""
    a, depth, held, at_zero = 100.0, 1e-9, 0, 0
    for k in range(100):
        v0 = -1e-3 * (1 + 0.0013 * k)
        x0 = [v0 * v0 / (2 * a) - depth, v0, 0.3]
        try:
            tr = wl.integrate(ROUNDED_DIP, x0, 0.001, detect_extrema=False, max_step=4e-5)
        except wl.ZenoError as err:
            tr = err.trajectory
            assert err.kind == "at_zero" and "with detect_extrema off" in str(err), x0
            assert tr.events.sequence() == ["touchdown"], x0
            assert ROUNDED_DIP.h(tr.events.x_after[0], tr.events.s_after[0])[2] >= 0.0, x0
            at_zero += 1
            continue
        e = tr.events
        assert e.sequence()[:1] == ["touchdown"], x0
        assert ROUNDED_DIP.h(e.x_after[0], e.s_after[0])[2] < 0.0, x0
        held += 1
        assert e.sequence() == ["touchdown", "liftoff"], x0
    assert held >= 1 and at_zero >= 1


def test_a_held_pending_guard_does_not_fire_inside_its_blanking():
    """Given as pending in contact, 1e-12 above zero and moving down, the liftoff guard
    dips and comes back up 2e-5 s later; blanked until 2e-10 s past that root, it must not
    fire before the blanking ends (a search from a sub-interval straddling it did)."""
    a, v0, x00 = 100.0, -1e-3, 1e-12
    root = (-v0 + math.sqrt(v0 * v0 - 2 * a * x00)) / a
    tr = wl.integrate(ROUNDED_DIP, [x00, v0, 0.3], 4e-5, s0=[1], armed=[0, 0, 2],
                      blank={"liftoff": root + 2e-10}, max_step=1e-6)
    assert np.all(tr.events.t >= root + 2e-10)


def test_bad_arming_codes_are_model_errors():
    for bad in ([1.0, 2.0], ["on", "off"], [None, 1]):
        with pytest.raises(wl.ModelError, match="integer arming codes"):
            wl.integrate(SOFT_GROUND, [0.5, 0.0], 0.1, armed=bad)
    undirected = wl.HybridSystem("undirected_twin", ("x", "v"), {"level": 0.0, "push": 0.0},
                                 [wl.Event("first", 0), wl.Event("second", +1)],
                                 _ballistic_rhs, _height, _stop_or_count,
                                 discrete={"n0": 0, "n1": 0})
    with pytest.raises(wl.ModelError, match=r"events \[0\] have no crossing direction"):
        wl.integrate(undirected, [-0.5, 1.5], 0.1, armed=[2, 1])
    assert wl.integrate(undirected, [-0.5, 1.5], 0.1, armed=[True, 2]).status == "end"


def test_simultaneous_events_apply_in_index_order():
    x0 = [-0.5, 1.5]                                # rises through x = 0 once before apex
    tr = wl.integrate(TWIN, x0, 1.0)
    assert tr.events.sequence() == ["first", "second"]
    assert tr.events.t[0] == tr.events.t[1]
    assert list(tr.s) == [1, 1]
    # when the first reset undoes the crossing, the second event does not happen
    tr2 = wl.integrate(TWIN, x0, 1.0, p={"push": 1.0})
    assert tr2.events.sequence()[:1] == ["first"]
    assert tr2.s[1] == 0 or tr2.events.t[1] > tr2.events.t[0]


@pytest.mark.parametrize("apex, fires", [(1e-7, True), (0.0, True), (-1e-7, False)])
def test_grazing_contact_is_detected_on_the_right_side(apex, fires):
    # x = apex - (t - 1)^2 / 2: the apex touches (or nearly touches) the guard x = 0
    x0 = [apex - 0.5, 1.0]
    tr = wl.integrate(TWIN, x0, 2.0, terminal="first")
    assert (tr.status == "terminal") == fires
    if fires:
        assert abs(tr.events.t[0] - (1.0 - math.sqrt(2 * apex))) < 1e-6
        assert abs(tr.events.transversality[0]) < 1e-2        # nearly tangential
    else:
        clearance, t_c, _ = tr.closest_approach["first"]
        assert abs(clearance - 1e-7) < 1e-12 and abs(t_c - 1.0) < 1e-6


def test_a_run_without_events_ends_in_its_start_discrete_state():
    """The final state is copied out of the integrator's work arrays before they are
    released (it used to be read after: this run's discrete state came out as the bits of
    its continuous state)."""
    tr = wl.integrate(TWIN, [-0.5 - 1e-7, 1.0], 2.0, terminal="first")
    assert tr.status == "end" and len(tr.events) == 0
    assert list(tr.s) == [0, 0]

def test_zeno_raises_a_typed_error_in_bounded_time(ball):
    start = time.perf_counter()
    with pytest.raises(wl.ZenoError) as info:
        wl.integrate(ball, [0.5, 0.0, 0.0], 100.0, p={"a": 0.0}, zeno_count=50)
    assert time.perf_counter() - start < 10.0
    traj = info.value.trajectory                     # nothing computed is lost
    assert traj.status == "zeno" and len(traj.events) >= 10
    t_inf = math.sqrt(2 * 0.5 / 9.81) * (1 + 2 * 0.5 / (1 - 0.5))   # accumulation time
    assert abs(traj.t - t_inf) < 1e-3


def test_failures_raise_typed_errors_with_the_partial_trajectory():
    with pytest.raises((wl.NonFiniteStateError, wl.StepSizeError)) as info:
        wl.integrate(BLOWUP, [1.0], 2.0)
    assert info.value.trajectory.t < 1.0 + 1e-6
    with pytest.raises(wl.MaxStepsError):
        wl.integrate(OSC, [1.0, 0.0], 100.0, max_steps=5)
    partial = wl.integrate(OSC, [1.0, 0.0], 100.0, max_steps=5, raise_on_failure=False)
    assert partial.status == "max_steps" and partial.t < 100.0


@K.rhs_kernel
def _cliff_rhs(x, s, p, out):          # x' = 1 up to x = 1, undefined (NaN) past it
    out[0] = 1.0 if x[0] <= 1.0 else math.nan


CLIFF = wl.HybridSystem("cliff", ("x",), {}, [], _cliff_rhs, _no_events, _identity_reset)


def _bounded(fn, seconds=20.0):
    """Run ``fn``; fail if it takes longer than ``seconds`` (a hang shows as a failure)."""
    start = time.perf_counter()
    try:
        fn()
    finally:
        assert time.perf_counter() - start < seconds


def test_a_non_finite_vector_field_at_the_start_raises_at_once(garcia):
    """Overflowing derivatives at the start (a zero first step before) or a NaN state
    derivative end in NonFiniteStateError with the partial trajectory, within max_steps."""
    def run():
        with pytest.raises(wl.NonFiniteStateError, match="NaN or infinite") as info:
            wl.integrate(garcia, [0.0, 1e300, 0.0, 0.0], 1.0, max_steps=10)
        assert info.value.trajectory.t == 0.0
    _bounded(run)


def test_a_vector_field_that_turns_nan_mid_run_is_not_reported_as_stiffness():
    def run():
        with pytest.raises(wl.NonFiniteStateError) as info:
            wl.integrate(CLIFF, [0.0], 3.0)
        assert 0.9 < info.value.trajectory.t <= 1.0 + 1e-9
    _bounded(run)


def test_rejected_steps_count_against_max_steps():
    """A run whose steps are all rejected stops at max_steps (it spun forever before)."""
    def run():
        with pytest.raises((wl.MaxStepsError, wl.NonFiniteStateError)):
            wl.integrate(CLIFF, [1.0 + 1e-12], 3.0, max_steps=10)
        tr = wl.integrate(CLIFF, [0.5], 3.0, max_steps=3, raise_on_failure=False)
        assert tr.stats["steps"] <= 3
    _bounded(run)


def test_bad_inputs_raise_model_errors(garcia):
    with pytest.raises(wl.ModelError, match="has 4 states"):
        wl.integrate(garcia, [0.1, 0.2], 1.0)
    with pytest.raises(wl.ModelError, match="no parameter 'slope'"):
        wl.integrate(garcia, [0.2, -0.2, 0.4, 0.0], 1.0, p={"slope": 0.01})
    with pytest.raises(wl.ModelError, match="t_span must advance"):
        wl.integrate(garcia, [0.2, -0.2, 0.4, 0.0], (1.0, 0.5))
    with pytest.raises(wl.ModelError, match="no event 'touchdown'"):
        wl.integrate(garcia, [0.2, -0.2, 0.4, 0.0], 1.0, terminal="touchdown")
    with pytest.raises(wl.ModelError, match="method must be 'dop853' or 'dp5'"):
        wl.integrate(garcia, [0.2, -0.2, 0.4, 0.0], 1.0, method="rk4")


def test_kernels_must_have_their_signature():
    def plain(x, s, p, out):
        out[0] = 0.0
    with pytest.raises(wl.ModelError, match="rhs_kernel"):
        wl.HybridSystem("bad", ("x",), {}, [], plain, _no_events, _identity_reset)


def test_fast_call_path_gives_the_dispatchers_results_and_checks_its_arguments(garcia,
                                                                                garcia_orbit):
    import importlib
    from walkerlab.hybrid.engine import integrate_core
    from walkerlab.hybrid.kernel_addresses import KernelAddresses, addresses_of
    integrate_module = importlib.import_module("walkerlab.hybrid.integrate")
    x0 = np.array(garcia_orbit.z)
    fast = wl.integrate(garcia, x0, 10.0, stm=True)
    run_core = integrate_module.run_core
    try:                                                      # numba's own dispatch
        integrate_module.run_core = lambda system, kernels, *args: integrate_core(*kernels,
                                                                                  *args)
        slow = wl.integrate(garcia, x0, 10.0, stm=True)
    finally:
        integrate_module.run_core = run_core
    assert np.array_equal(fast.x, slow.x) and np.array_equal(fast.stm, slow.stm)
    assert fast.events.sequence() == slow.events.sequence()
    # the addresses are worked out once per model, and again if its kernels change
    kernels, _ = integrate_module.kernel_args(garcia)
    first = addresses_of(garcia, kernels)
    assert addresses_of(garcia, kernels) is first
    assert np.array_equal(KernelAddresses(kernels).array, first)
    @wl.kernels.jac_kernel
    def another_jac(x, s, p, out):
        out[:, :] = 0.0
    changed = addresses_of(garcia, kernels[:1] + (another_jac,) + kernels[2:])
    assert not np.array_equal(changed[1], first[1]) and np.array_equal(changed[0], first[0])
    with pytest.raises(ValueError, match="9 kernels"):
        KernelAddresses(kernels[:3])
    args = list(integrate_module._core_entry()[1])
    assert len(args) == 20                                    # every array argument checked
    with pytest.raises(TypeError):                            # a wrong dtype goes to numba
        run_core(garcia, kernels, *([np.zeros(3)] + [np.zeros(1)] * 19))

def test_trajectory_fast_constructor_needs_every_field(garcia, garcia_orbit):
    from dataclasses import fields
    from walkerlab.hybrid.trajectory import Trajectory
    tr = wl.integrate(garcia, np.array(garcia_orbit.z), 1.0)
    values = {f.name: getattr(tr, f.name) for f in fields(Trajectory)}
    copy = Trajectory.from_fields(**values)
    assert all(getattr(copy, k) is v for k, v in values.items())
    with pytest.raises(AttributeError):                       # still frozen
        copy.t = 0.0
    del values["stats"]
    with pytest.raises(TypeError, match="missing"):
        Trajectory.from_fields(**values)
    # the event log's fast constructor gives what the dataclass constructor gives
    from walkerlab.hybrid.trajectory import EventLog
    log = tr.events
    arrays = [getattr(log, f.name) for f in fields(EventLog)]
    assert EventLog.from_arrays(*arrays) == EventLog(*arrays)


def test_prepared_integrator_gives_integrates_results_run_after_run(garcia, garcia_orbit):
    x0 = np.array(garcia_orbit.z)
    options = dict(terminal={"heelstrike": 2}, stm=True, rtol=1e-9, atol=1e-11)
    prepared = wl.Integrator(garcia, **options)
    once = wl.integrate(garcia, x0, 10.0, **options)
    for _ in range(2):                        # nothing of one run leaks into the next
        again = prepared.run(x0, 10.0)
        assert np.array_equal(again.x, once.x) and np.array_equal(again.stm, once.stm)
        assert again.events.sequence() == once.events.sequence()
        again.stm[:] = 0.0                    # the caller's arrays are its own
        again.p[:] = 0.0
    shifted = prepared.run(x0, (1.0, 11.0))
    assert shifted.t0 == 1.0 and np.allclose(shifted.x, once.x, rtol=0, atol=1e-12)
    assert np.array_equal(prepared.run(x0, [1.0, 11.0]).x, shifted.x)
    blanked = prepared.run(x0, 10.0, blank={"heelstrike": 0.5})
    assert blanked.events.t[0] > 0.5 and np.array_equal(prepared.run(x0, 10.0).x, once.x)
    # replaced model defaults are used by a prepared integrator built before
    import dataclasses
    saved = garcia.parameters
    try:
        garcia.parameters = tuple(dataclasses.replace(q, value=0.0095) if q.name == "gamma"
                                  else q for q in saved)
        assert np.array_equal(prepared.run(x0, 10.0).x,
                              wl.integrate(garcia, x0, 10.0, **options).x)
        assert prepared.run(x0, 10.0).p[garcia.parameter_index("gamma")] == 0.0095
    finally:
        garcia.parameters = saved
    with pytest.raises(TypeError, match="unknown integrator options"):
        wl.Integrator(garcia, rtoll=1e-9)
    with pytest.raises(wl.ModelError, match="rtol and atol"):
        wl.Integrator(garcia, rtol=0.0)
    with pytest.raises(wl.ModelError, match="t_span must advance"):
        prepared.run(x0, -1.0)


def test_options_are_one_value_merged_over_the_models_own_defaults(garcia, garcia_orbit):
    x0 = np.array(garcia_orbit.z)
    opts = wl.IntegratorOptions(rtol=1e-9, atol=1e-11, terminal={"heelstrike": 2})
    as_value = wl.integrate(garcia, x0, 10.0, options=opts)
    as_keywords = wl.integrate(garcia, x0, 10.0, rtol=1e-9, atol=1e-11, terminal={"heelstrike": 2})
    as_mapping = wl.integrate(garcia, x0, 10.0, options={"rtol": 1e-9, "atol": 1e-11},
                              terminal={"heelstrike": 2})
    assert np.array_equal(as_value.x, as_keywords.x) and np.array_equal(as_mapping.x, as_keywords.x)
    assert wl.Integrator(garcia, opts).options == opts
    # a model's own defaults apply under the caller's options, and a value is used whole
    import dataclasses
    stiff = dataclasses.replace(garcia, integrator_defaults={"rtol": 1e-9, "atol": 1e-11,
                                                             "terminal": {"heelstrike": 2}})
    assert np.array_equal(wl.integrate(stiff, x0, 10.0).x, as_keywords.x)
    assert wl.Integrator(stiff, rtol=1e-8).options.rtol == 1e-8
    assert wl.Integrator(stiff, rtol=1e-8).options.atol == 1e-11
    assert wl.Integrator(stiff, wl.IntegratorOptions()).options == wl.IntegratorOptions()
    assert wl.IntegratorOptions.resolve(stiff, save_steps=False).terminal == {"heelstrike": 2}
    with pytest.raises(TypeError, match="unknown integrator options"):
        opts.replace(rtoll=1.0)
    with pytest.raises(TypeError, match="unknown integrator options"):
        wl.Integrator(dataclasses.replace(garcia, integrator_defaults={"tol": 1.0}))


@pytest.mark.parametrize("bad, match", [
    ({"rtol": -1.0}, "rtol and atol must be positive"), ({"samples": 0}, "samples must be"),
    ({"event_tol": float("nan")}, "event_tol must be finite"),
    ({"zeno_dt": -1.0}, "zeno_dt must be finite and >= 0"), ({"max_step": 0.0}, "max_step"),
    ({"max_events": 0}, "max_events must be an integer >= 1")])
def test_options_out_of_range_are_refused_with_their_name(bad, match):
    with pytest.raises(wl.ModelError, match=match):
        wl.IntegratorOptions(**bad)
