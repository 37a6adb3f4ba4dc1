"""Typed errors raised by walkerlab.

Every failure the library can diagnose raises one of these, with a message that says what
to change. Catch :class:`WalkerlabError` to handle all of them.
"""

__all__ = ["WalkerlabError", "ClaimError"]


class WalkerlabError(Exception):
    """Base class of every error raised by walkerlab."""


class ClaimError(WalkerlabError, ValueError):
    """A claim record is malformed: unknown id, wrong notebook, duplicate, or missing claims."""
