"""Type checks of the scalars users give the library (counts, real numbers).

Each caller keeps its own message (it knows what the value means and what to change); these
only say whether a value is of the right kind, the same way everywhere.
"""

from __future__ import annotations

import numpy as np

__all__ = ["is_count", "is_real"]


def is_real(value) -> bool:
    """Whether ``value`` is a real number: a Python or numpy int or float, not a bool (it may
    still be infinite or NaN; callers check finiteness where it matters)."""
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def is_count(value) -> bool:
    """Whether ``value`` is an integer >= 1: a Python or numpy int, not a bool (``True``
    would otherwise pass as 1) and not a float (``2.0`` is refused: counts are integers)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool) and bool(value >= 1)
