"""walkerlab: hybrid (piecewise-smooth) dynamical systems and passive bipedal walkers.

The public API is re-exported here; see the API reference of the book for every entry point.
"""

from . import claims, errors, paths
from .claims import ClaimRecorder
from .errors import ClaimError, WalkerlabError

__version__ = "0.1.0"

__all__ = ["ClaimRecorder", "ClaimError", "WalkerlabError", "claims", "errors", "paths",
           "__version__"]
