"""Periodic orbits, continuation and bifurcations: the simplest walker (Garcia et al. 1998),
the bouncing ball (analytic orbits), and maps with known bifurcations."""

import importlib

import numpy as np
import pytest

import walkerlab as wl
from walkerlab.models import impact_map_jacobian, period_one_orbits


def garcia_guess(th, dth):
    return [th, dth, 2 * th, (1 - np.cos(2 * th)) * dth]


def test_garcia_stable_fixed_point_to_1e8(garcia_orbit):
    th, dth = wl.models.GARCIA_FIXED_POINT_0009
    assert abs(garcia_orbit.z[0] - th) < 1e-8 and abs(garcia_orbit.z[1] - dth) < 1e-8
    assert garcia_orbit.stable
    assert abs(garcia_orbit.time - 3.88246) < 1e-5          # stride time (toolchain probe)


def test_garcia_unstable_short_step_gait(garcia):
    orbit = wl.find_periodic_orbit(wl.PoincareMap(garcia, "heelstrike"),
                                   garcia_guess(0.1939, -0.2039))
    assert orbit.z[0] < 0.1945
    assert orbit.n_unstable == 1
    assert abs(orbit.multipliers[0] - 4.0) < 0.05
    assert abs(orbit.multipliers[0].imag) < 1e-12


def test_newton_failure_is_a_typed_error_with_history(garcia):
    with pytest.raises(wl.ConvergenceError) as info:
        wl.find_periodic_orbit(wl.PoincareMap(garcia, "heelstrike", t_max=20),
                               garcia_guess(0.6, -0.1), max_iter=5)
    assert info.value.history is not None


@pytest.fixture(scope="module")
def garcia_branch(garcia, garcia_orbit):
    pmap = wl.PoincareMap(garcia, "heelstrike")
    return wl.continuation(pmap, garcia_orbit, "gamma", wl.PseudoArclength(ds=2e-3, ds_max=5e-3),
                           wl.ContinuationSettings(bounds=(0.0, 0.0175), progress=False))


def test_garcia_continuation_locates_the_first_period_doubling(garcia_branch):
    flips = garcia_branch.of_kind("flip")
    assert len(flips) == 1
    assert abs(flips[0].parameter - 0.0151) < 2e-4
    mu = flips[0].multipliers
    assert np.min(np.abs(mu + 1.0)) < 1e-6                   # a multiplier at -1, located
    lam = garcia_branch.parameter_values
    stable = garcia_branch.stable
    assert np.all(stable[lam < flips[0].parameter - 1e-4])
    assert not np.any(stable[lam > flips[0].parameter + 1e-4])


def test_garcia_switches_to_and_follows_the_period_two_branch(garcia_branch):
    flip = garcia_branch.of_kind("flip")[0]
    br2 = wl.switch_branch(garcia_branch, flip, wl.PseudoArclength(ds=1e-3),
                           wl.ContinuationSettings(bounds=(0.0, 0.0185), max_points=60,
                                                   progress=False))
    assert br2.map.period == 2
    lam = br2.parameter_values
    assert lam.max() > 0.017 and np.all(lam > flip.parameter - 1e-5)
    # a genuine period-2 orbit: the one-stride map does not fix it
    pt = br2.points[len(br2) // 2]
    one = garcia_branch.map.evaluate(pt.z, pt.orbit.p).image
    assert np.max(np.abs(one - pt.z)) > 1e-3
    # stable just past the flip (supercritical), then its own flip (period 4)
    assert br2.points[2].orbit.stable
    assert len(br2.of_kind("flip")) == 1 and 0.0172 < br2.of_kind("flip")[0].parameter < 0.0182


def test_bouncing_ball_orbits_and_multipliers_equal_the_analytic_ones(ball, ball_orbits):
    pmap = wl.PoincareMap(ball, "impact", shift={"theta": 2 * np.pi}, t_max=10,
                          min_return_time=1e-2)
    for x in ball_orbits:
        orbit = wl.find_periodic_orbit(pmap, x + np.array([0.0, 0.02, 0.02]))
        assert np.max(np.abs(orbit.z - x)) < 1e-8
        exact = np.linalg.eigvals(impact_map_jacobian(x[2], 0.12, 3 * np.pi, 0.5))
        ours = orbit.multipliers[np.abs(orbit.multipliers) > 1e-6]
        assert np.max(np.abs(np.sort_complex(ours) - np.sort_complex(exact))) < 1e-8
        assert abs(orbit.time - 2 / 3) < 1e-12


# ---- maps with known bifurcations ------------------------------------------------------

def _map(step, dim, params):
    return wl.DiscreteMap(step, dim, params)


@pytest.mark.parametrize("kind, step, start, p0, where", [
    ("fold", lambda z, p: z + p[0] - z ** 2, [-0.5], 0.25, 0.0),              # mu = z^2
    ("flip", lambda z, p: p[0] * z * (1 - z), [0.6], 2.8, 3.0),              # logistic
    ("branch_point", lambda z, p: (1 + p[0]) * z - z ** 3, [0.0], -0.2, 0.0),  # pitchfork
])
def test_map_bifurcations_are_detected_and_located(kind, step, start, p0, where):
    fmap = _map(step, 1, {"mu": p0})
    direction = -1 if kind == "fold" else 1
    br = wl.continuation(fmap, start, "mu", wl.PseudoArclength(ds=0.02, ds_max=0.05),
                         wl.ContinuationSettings(bounds=(-1.0, 3.3), max_points=40,
                                                 progress=False), direction=direction)
    found = br.of_kind(kind)
    assert found, br.summary()
    assert abs(found[0].parameter - where) < 1e-7


def test_stop_at_ends_the_branch_at_its_first_flip_located_as_without_it():
    fmap = _map(lambda z, p: p[0] * z * (1 - z), 1, {"mu": 2.8})
    alg = wl.PseudoArclength(ds=0.02, ds_max=0.05)
    full = wl.continuation(fmap, [0.6], "mu", alg,
                           wl.ContinuationSettings(bounds=(-1.0, 3.3), progress=False))
    short = wl.continuation(fmap, [0.6], "mu", alg,
                            wl.ContinuationSettings(bounds=(-1.0, 3.3), progress=False,
                                                    stop_at="flip"))
    assert "stopped at the first flip (stop_at)" in short.stop_reason
    assert full.parameter_values.max() > 3.25 > short.parameter_values.max() > 3.0
    assert len(short.bifurcations) == 1
    assert short.bifurcations[0].parameter == full.of_kind("flip")[0].parameter


def test_a_flip_is_located_by_full_newton_where_the_quasi_newton_corrector_fails(monkeypatch):
    """Inside a bracket the quasi-Newton corrector (seeded with the bracket start's
    Jacobian) can stall; each trial point is then corrected by full Newton once. Here the
    quasi-Newton corrector is made to fail at every trial point of the location."""
    C = importlib.import_module("walkerlab.analysis.continuation")
    real_locate = C._locate
    retries = []

    def locate_with_stalling_broyden(prob, *args, **kwargs):
        def stall(*_a, **_k):
            raise wl.ConvergenceError("quasi-Newton corrector stalls (made to, for the test)")
        real_newton = prob.newton

        def counted_newton(*a, **k):
            retries.append(1)
            return real_newton(*a, **k)
        prob.correct, prob.newton = stall, counted_newton
        try:
            return real_locate(prob, *args, **kwargs)
        finally:
            del prob.correct, prob.newton

    monkeypatch.setattr(C, "_locate", locate_with_stalling_broyden)
    fmap = _map(lambda z, p: p[0] * z * (1 - z), 1, {"mu": 2.8})
    br = wl.continuation(fmap, [0.6], "mu", wl.PseudoArclength(ds=0.02, ds_max=0.05),
                         wl.ContinuationSettings(bounds=(-1.0, 3.3), progress=False))
    flip = br.of_kind("flip")[0]
    assert retries and "not located" not in flip.detail
    assert abs(flip.parameter - 3.0) < 1e-7


def test_continuation_refuses_bounds_that_exclude_the_start():
    fmap = _map(lambda z, p: p[0] * z * (1 - z), 1, {"mu": 2.8})
    with pytest.raises(wl.ModelError, match=r"mu=2.8 lies outside the bounds \(3.0, 3.3\)"):
        wl.continuation(fmap, [0.6], "mu", wl.PseudoArclength(ds=0.02),
                        wl.ContinuationSettings(bounds=(3.0, 3.3), progress=False))


def test_pitchfork_branch_switching_finds_the_two_new_branches():
    fmap = _map(lambda z, p: (1 + p[0]) * z - z ** 3, 1, {"mu": -0.2})
    settings = wl.ContinuationSettings(bounds=(-1, 0.5), progress=False)
    br = wl.continuation(fmap, [0.0], "mu", wl.PseudoArclength(ds=0.02, ds_max=0.05), settings)
    bp = br.of_kind("branch_point")[0]
    up = wl.switch_branch(br, bp, wl.PseudoArclength(ds=0.05), settings, direction=1)
    z, mu = up.z[:, 0], up.parameter_values
    assert np.max(np.abs(z ** 2 - mu)) < 1e-8                     # z = ±sqrt(mu)
    assert np.all(up.stable[1:])                                  # supercritical: stable


def test_neimark_sacker_of_a_planar_map():
    # z' = (1 + mu) R(w) z - |z|^2 z: a Neimark-Sacker bifurcation at mu = 0
    w = 0.7

    def step(z, p):
        c, s = np.cos(w), np.sin(w)
        r2 = z @ z
        return (1 + p[0]) * np.array([c * z[0] - s * z[1], s * z[0] + c * z[1]]) - r2 * z
    br = wl.continuation(_map(step, 2, {"mu": -0.3}), [0.0, 0.0], "mu",
                         wl.PseudoArclength(ds=0.05, ds_max=0.05),
                         wl.ContinuationSettings(bounds=(-1, 0.2), progress=False))
    ns = br.of_kind("neimark_sacker")
    assert len(ns) == 1 and abs(ns[0].parameter) < 1e-7
    assert f"{w:.6f}" in ns[0].detail


# ---- grazing: a forced linear oscillator whose orbit reaches a (non-impacting) wall ------

@wl.kernels.rhs_kernel
def _forced(x, s, p, out):            # x'' + 2 zeta x' + x = cos(theta), theta' = omega
    out[0] = x[1]
    out[1] = np.cos(x[2]) - 2.0 * p[0] * x[1] - x[0]
    out[2] = p[1]


@wl.kernels.events_kernel
def _strobe_and_wall(x, s, p, out):
    out[0] = np.sin(x[2])             # stroboscopic section theta = 0 mod 2 pi
    out[1] = x[0] - p[2]              # the wall x = sigma (monitored; its reset is identity)


@wl.kernels.reset_kernel
def _identity(i, x, s, p, xo, so):
    xo[:] = x
    so[:] = s


def test_grazing_is_located_where_the_orbit_amplitude_meets_the_wall():
    zeta, omega = 0.1, 0.8
    amplitude = 1.0 / np.hypot(1 - omega ** 2, 2 * zeta * omega)
    model = wl.HybridSystem("forced_oscillator", ("x", "v", "theta"),
                            {"zeta": zeta, "omega": omega, "sigma": amplitude + 0.3},
                            [wl.Event("strobe", +1), wl.Event("wall", +1)], _forced,
                            _strobe_and_wall, _identity)
    strobe = wl.PoincareMap(model, "strobe", free=["x", "v"], t_max=20)
    orbit = wl.find_periodic_orbit(strobe, [0.0, 0.0])
    branch = wl.continuation(strobe, orbit, "sigma", wl.PseudoArclength(ds=0.05, ds_max=0.1),
                             wl.ContinuationSettings(bounds=(amplitude - 0.3, 5), grazing=["wall"],
                                                     progress=False), direction=-1)
    grazes = branch.of_kind("grazing")
    assert len(grazes) == 1 and grazes[0].detail.startswith("wall")
    assert abs(grazes[0].parameter - amplitude) < 1e-7


def test_neimark_sacker_angle_tells_a_pair_on_the_circle_from_a_neutral_saddle():
    on_circle = [np.exp(0.7j), np.exp(-0.7j), 0.3]
    assert abs(wl.neimark_sacker_angle(on_circle) - 0.7) < 1e-12
    assert np.isnan(wl.neimark_sacker_angle([4.0, 0.25, 0.3]))          # real pair, product 1
    assert np.isnan(wl.neimark_sacker_angle([1.3 * np.exp(0.7j), 1.3 * np.exp(-0.7j)]))


@pytest.mark.parametrize("angle, margin, genuine", [
    (0.7, 0.3, True), (np.pi - 0.7, 0.3, True), (0.2, 0.3, False), (np.pi - 0.2, 0.3, False),
    (0.2, 0.1, True), (2 * np.pi / 3, 0.3, True)])      # 1:3 is not excluded
def test_a_genuine_neimark_sacker_pair_lies_away_from_the_strong_resonances(angle, margin, genuine):
    mu = [np.exp(1j * angle), np.exp(-1j * angle), 0.4]
    assert wl.is_genuine_neimark_sacker(mu, margin) is genuine
    assert wl.is_genuine_neimark_sacker([4.0, 0.25, 0.3], margin) is False   # no pair at all


def test_a_mapping_p_changes_only_its_entries_of_the_start_orbits_parameters():
    """Continuing from an orbit with ``p={"a": ...}`` keeps the orbit's own value of the
    continuation parameter (it used to fall back to the map's default)."""
    fmap = wl.DiscreteMap(lambda z, p: z + p[0] - z ** 2 + p[1] * (z - np.sqrt(p[0])), 1,
                          {"mu": 0.25, "a": 0.0})
    orbit = wl.find_periodic_orbit(fmap, [0.6], p={"mu": 0.36})       # z = 0.6 at mu = 0.36
    br = wl.continuation(fmap, orbit, "mu", wl.PseudoArclength(ds=0.01),
                         wl.ContinuationSettings(max_points=3, progress=False), p={"a": 0.1})
    assert br.parameter_values[0] == 0.36
    assert abs(br.z[0, 0] - 0.6) < 1e-10 and br.points[0].orbit.p[1] == 0.1
    with pytest.raises(wl.ModelError, match="expected 2 parameters"):
        wl.continuation(fmap, orbit, "mu", settings=wl.ContinuationSettings(progress=False),
                        p=[0.36])


# ---- the continuation's values: algorithms and settings ---------------------------------

@pytest.mark.parametrize("make, match", [
    (lambda: wl.PseudoArclength(ds=0.0), "ds must be a positive"),
    (lambda: wl.PseudoArclength(ds=-1e-3), "ds must be a positive"),
    (lambda: wl.PseudoArclength(ds_min=1e-2, ds_max=1e-3), "ds_min=0.01 exceeds ds_max=0.001"),
    (lambda: wl.PseudoArclength(ds=1e-9), "ds=1e-09 is below ds_min"),
    (lambda: wl.PseudoArclength(max_turn=4.0), r"max_turn must be an angle in \(0, pi\]"),
    (lambda: wl.PseudoArclength(scale=np.inf), "scale must be a positive finite"),
    (lambda: wl.PseudoArclength(corrector_max_iter=0), "corrector_max_iter must be a positive"),
    (lambda: wl.PseudoArclength(tangent=[0.0, 0.0]), "tangent must be a finite non-zero"),
    (lambda: wl.ContinuationSettings(detect=("fold", "cusp")), "unknown bifurcation test 'cusp'"),
    (lambda: wl.ContinuationSettings(detect=("grazing",)), "grazing is monitored with grazing="),
    (lambda: wl.ContinuationSettings(detect=("fold", "fold")), "names a test twice"),
    (lambda: wl.ContinuationSettings(bounds=(0.5, -0.5)), "bounds must be an increasing pair"),
    (lambda: wl.ContinuationSettings(bounds=(0.5, 0.5)), "bounds must be an increasing pair"),
    (lambda: wl.ContinuationSettings(max_points=0), "max_points must be a positive integer"),
    (lambda: wl.ContinuationSettings(tol=0.0), "tol must be a positive"),
    (lambda: wl.ContinuationSettings(method="spline"), "method must be 'analytic' or 'fd'"),
    (lambda: wl.Natural([]), "values is empty"),
    (lambda: wl.ContinuationSettings(detect=("fold",), stop_at=("flip",)),
     "stop_at names 'flip', which is not detected"),
    (lambda: wl.ContinuationSettings(stop_at="grazing"), "stop_at names 'grazing'"),
])
def test_continuation_values_refuse_what_cannot_work(make, match):
    with pytest.raises(wl.ModelError, match=match):
        make()


def test_continuation_values_are_frozen_and_keep_a_first_step_above_ds_max():
    alg = wl.PseudoArclength(ds=0.05, tangent=np.array([1.0, 0.0]))    # ds > ds_max: allowed
    assert alg.tangent == (1.0, 0.0) and alg.ds_max == 1e-2
    with pytest.raises(AttributeError):
        alg.ds = 1.0
    assert wl.ContinuationSettings(detect="flip").detect == ("flip",)
    fmap = _map(lambda z, p: z + p[0] - z ** 2, 1, {"mu": 0.25})
    with pytest.raises(wl.ModelError, match="unknown continuation algorithm"):
        wl.continuation(fmap, [0.5], "mu", {"ds": 0.1})
    with pytest.raises(wl.ModelError, match="reverse the values"):
        wl.continuation(fmap, [0.5], "mu", wl.Natural([0.3]), direction=-1)


def test_natural_steps_follow_a_known_branch_with_a_secant_predictor():
    """z = sqrt(mu) is the stable fixed point of z + mu - z^2; natural steps in mu find it at
    each value, the third and later solves starting from the secant through the last two."""
    fmap = _map(lambda z, p: z + p[0] - z ** 2 + p[1], 1, {"mu": 0.25, "b": 0.0})
    values = [0.3, 0.35, 0.4, 0.5]
    nat = wl.continuation(fmap, [0.5], "mu", wl.Natural(values),
                          wl.ContinuationSettings(progress=False), p={"b": 0.0})
    assert isinstance(nat, wl.NaturalBranch) and len(nat) == 4 and nat.parameters == ("mu",)
    assert np.array_equal(nat.parameter_values, values)
    assert np.max(np.abs(nat.z[:, 0] - np.sqrt(values))) < 1e-10
    assert nat[-1].parameter("mu") == 0.5 and all(o.stable for o in nat)
    # two parameters moved together: mu + b is what matters, z = sqrt(mu + b)
    both = wl.continuation(fmap, [0.5], ("mu", "b"),
                           wl.Natural([[0.3, 0.01], [0.35, 0.02], [0.4, 0.03]]),
                           wl.ContinuationSettings(progress=False))
    assert both.values.shape == (3, 2)
    assert np.max(np.abs(both.z[:, 0] - np.sqrt([0.31, 0.37, 0.43]))) < 1e-10
    with pytest.raises(wl.ModelError, match="several parameters"):
        both.parameter_values
    with pytest.raises(wl.ModelError, match="got 1 values for a step"):
        wl.continuation(fmap, [0.5], ("mu", "b"), wl.Natural([[0.1]]),
                        wl.ContinuationSettings(progress=False))


def test_step_across_tells_a_jump_from_a_corner():
    """A map that jumps by 1 in its first coordinate at mu = 0, and one whose second
    coordinate turns a corner there (slope 1 below, 4 above)."""
    step = 1e-3
    jump = _map(lambda z, p: np.array([p[0] + (p[0] > 0), 2 * p[0]]), 2, {"mu": 0.0})
    t = wl.step_across(jump, [0.0, 0.0], "mu", 0.0, step)
    assert t.coordinate == 0 and abs(t.across[0] - (1 + step)) < 1e-12
    assert t.jump_ratio > 100 and abs(t.rate_below - 2) < 1e-9 and abs(t.rate_above - 2) < 1e-9
    # (a corner's steps across are the mean of those beside it: the cubic term in the first
    # coordinate makes it the one picked, and it has no jump)
    corner = _map(lambda z, p: np.array([p[0] + 1e3 * p[0] ** 3, p[0] if p[0] < 0 else 4 * p[0]]),
                  2, {"mu": 0.0})
    c = wl.step_across(corner, [0.0, 0.0], "mu", 0.0, step)
    assert c.coordinate == 0 and c.jump_ratio < 1.01
    assert abs(c.rate_below - 1) < 1e-9 and abs(c.rate_above - 4) < 1e-9


def test_quasi_newton_corrector_finds_full_newtons_branch_with_few_jacobians(garcia_orbit):
    """The default corrector (Broyden-updated chord) lands on the same branch points and
    bifurcations as full Newton, with one full Jacobian per point (plus the located
    bifurcation's trial points) instead of one per iteration."""
    pmap = wl.PoincareMap(wl.models.simplest_walker(), "heelstrike")
    settings = wl.ContinuationSettings(bounds=(0.0, 0.0175), max_points=25, progress=False)
    quasi = wl.continuation(pmap, garcia_orbit, "gamma",
                            wl.PseudoArclength(ds=2e-3, ds_max=5e-3), settings)
    newton = wl.continuation(pmap, garcia_orbit, "gamma",
                             wl.PseudoArclength(ds=2e-3, ds_max=5e-3, chord=False), settings)
    f_q, f_n = quasi.of_kind("flip"), newton.of_kind("flip")
    assert len(f_q) == len(f_n) == 1
    assert abs(f_q[0].parameter - f_n[0].parameter) < 1e-9
    ev_q, ev_n = quasi.evaluations, newton.evaluations
    assert ev_n["plain"] == 0 and ev_n["full"] > 2 * len(newton)
    assert ev_q["full"] < 0.6 * ev_n["full"], (ev_q, ev_n)
    assert quasi.to_record().evaluations == ev_q


def test_quasi_newton_corrector_gives_up_after_one_refreshed_jacobian():
    """A corrector that stalls refreshes its Jacobian once, then fails with a typed error
    (the step is then halved), instead of running full Newton iterations."""
    from walkerlab.analysis.continuation import _Problem
    # G = F(z) - z = 1 + mu sin z has no zero for mu = 0.1: every residual is about 1
    fmap = _map(lambda z, p: z + 1.0 + p[0] * np.sin(z), 1, {"mu": 0.1})
    prob = _Problem(fmap, "mu", None, "fd", ())
    with pytest.raises(wl.ConvergenceError, match="did not converge"):
        prob.correct(np.array([0.3, 0.1]), np.array([0.0, 1.0]), 1e-12, 8,
                     np.array([[0.1 * np.cos(0.3), np.sin(0.3)]]))
    assert prob.full == 1 and prob.plain < 6


class _CountingMap(wl.DiscreteMap):
    """A DiscreteMap that counts its evaluations with and without Jacobians."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.counts = {"plain": 0, "full": 0}

    def evaluate(self, z, p=None, *, jacobian=False, params=(), method="analytic"):
        self.counts["full" if jacobian or params else "plain"] += 1
        return super().evaluate(z, p, jacobian=jacobian, params=params, method=method)


def test_quasi_newton_orbit_search_matches_newton_with_two_jacobians():
    """Hénon map (a = 1.2, b = 0.3): both searches find its fixed point to 1e-12 from a rough
    guess; the quasi-Newton one computes the Jacobian at the start and at the solution (and
    where a refresh is needed), the classic one at every trial point."""
    def henon(z, p):
        return np.array([1.0 - p[0] * z[0] ** 2 + z[1], p[1] * z[0]])
    a, b = 1.2, 0.3
    x = (-(1 - b) + np.sqrt((1 - b) ** 2 + 4 * a)) / (2 * a)
    exact = np.array([x, b * x])
    found = {}
    for quasi in (True, False):
        fmap = _CountingMap(henon, 2, {"a": a, "b": b})
        orbit = wl.find_periodic_orbit(fmap, exact + [0.05, -0.03], tol=1e-13,
                                       quasi_newton=quasi)
        assert np.max(np.abs(orbit.z - exact)) < 1e-12
        found[quasi] = (orbit, fmap.counts)
    (oq, cq), (on, cn) = found[True], found[False]
    assert np.max(np.abs(oq.multipliers - on.multipliers)) < 1e-10
    assert cn["plain"] == 0 and cn["full"] == on.iterations + 1
    assert cq["full"] <= 3 < cq["plain"], cq
