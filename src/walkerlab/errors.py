"""Typed errors raised by walkerlab.

Every failure the library can diagnose raises one of these, with a message that says what
to change. Catch :class:`WalkerlabError` to handle all of them. Errors raised while
integrating carry the partial result as ``error.trajectory``, so nothing computed is lost.
"""

__all__ = ["WalkerlabError", "ModelError", "IntegrationError", "StepSizeError",
           "MaxStepsError", "NonFiniteStateError", "EventError", "ZenoError", "SlidingError",
           "SectionError",
           "ConvergenceError", "ContinuationError", "SweepError"]


class WalkerlabError(Exception):
    """Base class of every error raised by walkerlab."""


class ModelError(WalkerlabError, ValueError):
    """A model definition or its inputs are inconsistent (names, sizes, kernel signatures)."""


class IntegrationError(WalkerlabError, RuntimeError):
    """Integration stopped before reaching its goal.

    Attributes
    ----------
    trajectory : walkerlab.Trajectory or None
        Everything computed up to the failure.
    """

    def __init__(self, message, trajectory=None):
        super().__init__(message)
        self.trajectory = trajectory


class StepSizeError(IntegrationError):
    """The step size fell below the resolution of the time variable (stiff or singular)."""


class MaxStepsError(IntegrationError):
    """More steps than ``max_steps`` were needed."""


class NonFiniteStateError(IntegrationError):
    """The state became NaN or infinite (a singular vector field or a diverging solution)."""


class EventError(IntegrationError):
    """Events misbehaved: too many events (``max_events``)."""


class ZenoError(EventError):
    """Chattering: events accumulate in time (a Zeno sequence) without the state settling.

    Attributes
    ----------
    kind : str
        How it was detected: ``"accumulation"`` (``zeno_count`` event instants closer than
        ``zeno_dt``), ``"unarmed_return"`` (an event came back through its guard before it
        could arm) or ``"at_zero"`` (an event another reset left at its guard crossed it
        with no point on the side it crosses from), or ``""`` when not known.
    """

    def __init__(self, *args, kind: str = ""):
        super().__init__(*args)
        self.kind = kind


class SlidingError(ZenoError):
    """The motion slides on a switching surface (Filippov sliding): on both sides of the
    surface the vector field points into it, so the events can only switch back and forth.

    Attributes
    ----------
    surface : str
        The event whose guard the motion sits on and which the vector field of the mode it
        is in carries across at once.
    """

    def __init__(self, *args, kind: str = "", surface: str = ""):
        super().__init__(*args, kind=kind)
        self.surface = surface


class SectionError(IntegrationError):
    """A Poincaré section was not reached (the orbit fell, or left the section's domain)."""


class MotionEndedError(SectionError):
    """Before it reached the section the motion reached an event that ends it (an event
    declared with ``ends_motion=True``, such as the simplest walker's fall)."""


class ConvergenceError(WalkerlabError, RuntimeError):
    """Newton's method (or another iteration) did not converge.

    Attributes
    ----------
    history : list of dict
        One entry per iteration: residual norm, step norm and whatever else was measured.
    """

    def __init__(self, message, history=None):
        super().__init__(message)
        self.history = history or []


class ContinuationError(WalkerlabError, RuntimeError):
    """Continuation could not proceed (step size underflow); the partial branch is attached.

    Attributes
    ----------
    branch : walkerlab.Branch or None
    """

    def __init__(self, message, branch=None):
        super().__init__(message)
        self.branch = branch


class SweepError(WalkerlabError, RuntimeError):
    """Points of a parameter sweep failed (``on_error="raise"``).

    Attributes
    ----------
    result : SweepResult
        Everything that was computed, with the failing points marked (their values NaN);
        finished chunks are also in the sweep's store, so a rerun recomputes nothing else.
    """

    def __init__(self, message, result=None):
        super().__init__(message)
        self.result = result
