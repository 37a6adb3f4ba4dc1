"""The values that travel between the engine's parts: the model's kernels (:class:`Model`),
the work arrays of one integration (:class:`Workspace`) and the growing records of its
events and steps (:class:`EventRecord`, :class:`StepRecord`). numba passes each of these
namedtuples as one value."""

from collections import namedtuple

import numba as nb
import numpy as np

from .layout import N_ERR_EVENT, N_INFO

#: the model's nine kernels (absent ones replaced by placeholders) and its capability flags
Model = namedtuple("Model", "rhs jac rhs_p events egrad egrad_p reset rjac rjac_p caps")

#: the work arrays of one integration (n states, m events, N = n + n kt augmented states):
#:
#: * ``Y`` (N) the augmented state ``[x, S]``, ``s`` the discrete state; ``K`` the stages,
#:   ``Ynew``/``Ytmp`` the step's end and a stage input, ``Dc`` the dense-output coefficients;
#: * ``J``, ``Jp_full``, ``Jp_fd``, ``w1``, ``w2``, ``wx``, ``wp``: Jacobians and scratch of
#:   the sensitivities; ``xs``, ``xb``, ``fb``, ``hw``: scratch states, rates, event values;
#: * event functions: ``hs``/``hd`` at the step's samples and their time derivatives,
#:   ``hcur`` at the current point, ``hbefore`` before an instant's resets,
#:   ``h_ahead``/``h_behind`` along the flow (:func:`~.guards.guard_motion`);
#: * arming (bools per event): ``armed``, ``armed_scan`` (during a step's scan),
#:   ``pending``, ``held``, ``fresh_pending`` (made pending by the instant the current step
#:   starts at; see the module docstring of :mod:`walkerlab.hybrid.engine`),
#:   ``leaving`` (bounced, must arm before it crosses again), ``cand_flag``/``cand_theta``
#:   (roots found in this step and their step fractions), ``applied`` (fired this instant);
#: * results: ``occ`` occurrences, ``S_pre`` the sensitivities before the last reset,
#:   ``clear_v``/``clear_t``/``clear_x`` closest approaches, ``info`` the counters.
Workspace = namedtuple("Workspace", (
    "Y s K Ynew Ytmp Dc J Jp_full Jp_fd w1 w2 wx wp xs xb fb hw hs hd hcur hbefore h_ahead "
    "h_behind armed armed_scan pending held fresh_pending cand_theta cand_flag applied leaving "
    "occ S_pre "
    "clear_v clear_t clear_x info"))

#: the event log: time, index, states and discrete states before and after, transversality
EventRecord = namedtuple("EventRecord", "t i xb xa sb sa tr")

#: the step record: time, state, discrete state of each saved point
StepRecord = namedtuple("StepRecord", "t x s")


@nb.njit(cache=True)
def allocate(x0, s0, S0, p, m, n_stages_total, n_coefficients, samples, nsp):
    """A :class:`Workspace` for a run from ``(x0, S0)``, ``s0`` (owned arrays: the caller
    borrows them, see :mod:`walkerlab.hybrid._nrt`)."""
    n = x0.size
    kt = S0.shape[1]
    N = n + n * kt
    Y = np.empty(N)
    Y[:n] = x0
    if kt > 0:
        Y[n:] = S0.ravel()
    info = np.zeros(N_INFO, dtype=np.int64)
    info[N_ERR_EVENT] = -1
    return Workspace(
        Y=Y, s=s0.copy(), K=np.zeros((n_stages_total, N)), Ynew=np.empty(N), Ytmp=np.empty(N),
        Dc=np.zeros((n_coefficients, N)), J=np.empty((n, n)), Jp_full=np.empty((n, p.size)),
        Jp_fd=np.empty((n, nsp)), w1=np.empty(n), w2=np.empty(n), wx=np.empty(n),
        wp=np.empty(p.size), xs=np.empty(n), xb=np.empty(n), fb=np.empty(n), hw=np.empty(m),
        hs=np.empty((samples + 1, m)), hd=np.zeros((samples + 1, m)), hcur=np.empty(m),
        hbefore=np.empty(m), h_ahead=np.empty(m), h_behind=np.empty(m),
        armed=np.zeros(m, dtype=np.bool_), armed_scan=np.zeros(m, dtype=np.bool_),
        pending=np.zeros(m, dtype=np.bool_), held=np.zeros(m, dtype=np.bool_),
        fresh_pending=np.zeros(m, dtype=np.bool_),
        cand_theta=np.empty(m), cand_flag=np.zeros(m, dtype=np.bool_),
        applied=np.zeros(m, dtype=np.bool_), leaving=np.zeros(m, dtype=np.bool_),
        occ=np.zeros(m, dtype=np.int64), S_pre=np.zeros((n, kt)), clear_v=np.full(m, np.inf),
        clear_t=np.full(m, np.nan), clear_x=np.full((m, n), np.nan), info=info)


@nb.njit(cache=True)
def new_records(n, nsd, save_steps):
    """Empty event and step records (with room for 16 events and 64 steps, or one step
    when steps are not saved)."""
    cap_e = 16
    events = EventRecord(np.empty(cap_e), np.empty(cap_e, dtype=np.int64),
                         np.empty((cap_e, n)), np.empty((cap_e, n)),
                         np.empty((cap_e, nsd), dtype=np.int64),
                         np.empty((cap_e, nsd), dtype=np.int64), np.empty(cap_e))
    cap_s = 64 if save_steps else 1
    steps = StepRecord(np.empty(cap_s), np.empty((cap_s, n)),
                       np.empty((cap_s, nsd), dtype=np.int64))
    return events, steps
