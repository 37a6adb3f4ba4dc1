"""Progress lines for long computations (continuation, sweeps)."""

from __future__ import annotations

import time
from typing import Callable

__all__ = ["Progress"]


class Progress:
    """Prints ``[label  12.3 s] message`` at most every ``every`` seconds.

    Parameters
    ----------
    label : str
        Prefix of every line (the computation's name).
    on : bool, "all" or callable
        False: silent; True: throttled lines on stdout; "all": every message; a callable
        receives every message instead of printing.
    every : float
        Minimum seconds between two printed lines (``force=True`` prints regardless).
    """

    def __init__(self, label: str, on: bool | str | Callable = True, every: float = 5.0):
        self.label = label
        self.on = on
        self.every = every
        self.start = self.last = time.perf_counter()

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def __call__(self, message: str, force: bool = False) -> None:
        now = time.perf_counter()
        if callable(self.on):
            self.on(message)
        elif self.on and (force or self.on == "all" or now - self.last > self.every):
            print(f"[{self.label} {now - self.start:6.1f} s] {message}", flush=True)
            self.last = now
