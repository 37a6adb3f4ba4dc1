"""One line on stderr when a process starts a long compilation (a cold or invalidated cache).

The integrator core and a walker's generated kernels take about a minute each to compile
the first time (numba, on an empty cache; then they are cached on disk and a new process
loads them in a second or two). So that a first run does not sit at a silent prompt,
walkerlab prints one line to stderr as such a compilation starts, e.g.::

    walkerlab: compiling the integrator (first run on this cache; about 1-2 min on a 2-core machine, then cached; ...)

It is printed only when numba actually compiles (a cache hit prints nothing), at most once
per process and kind. Silence it with the environment variable
``WALKERLAB_COMPILE_NOTICE=0`` (the repository's scripts do: the book check rejects stderr
output in executed notebooks) or :func:`set_enabled`.

The decision is numba's own: the notice hangs on numba's ``numba:compile`` event, which
numba fires only after it found no usable entry in its on-disk cache.
"""

from __future__ import annotations

import os
import re
import sys
from typing import Callable

from numba.core import event as _event

__all__ = ["ENV", "enabled", "set_enabled", "notice", "watch", "watch_generated", "shown"]

#: the environment variable that silences the notices ("0", "false", "no", "off")
ENV = "WALKERLAB_COMPILE_NOTICE"

_override: bool | None = None
_shown: set = set()
#: (predicate on the compiled Python function, key, message) in registration order
_watched: list = []


def enabled() -> bool:
    """Whether notices are printed: :func:`set_enabled`'s value if set, else the
    environment variable :data:`ENV` (default on)."""
    if _override is not None:
        return _override
    return os.environ.get(ENV, "1").strip().lower() not in ("0", "false", "no", "off")


def set_enabled(on: bool | None) -> None:
    """Turn the notices on or off for this process (``None``: back to :data:`ENV`)."""
    global _override
    _override = None if on is None else bool(on)


def shown() -> frozenset:
    """The keys of the notices printed (or due, when silenced) in this process."""
    return frozenset(_shown)


def notice(key: str, message: str, stream=None) -> bool:
    """Print ``walkerlab: <message>`` to stderr once per ``key`` and process; returns
    whether it printed."""
    if key in _shown:
        return False
    _shown.add(key)
    if not enabled():
        return False
    print(f"walkerlab: {message}", file=stream or sys.stderr, flush=True)
    return True


def watch(predicate: Callable, key: str, message: str) -> None:
    """Print ``message`` (once, under ``key``) when numba starts compiling a function for
    which ``predicate(py_func)`` is true."""
    _watched.append((predicate, key, message))


_GENERATED = re.compile(r"^(?P<stem>\w+?)_[0-9a-f]{16}$")


def watch_generated(stem: Callable[[str], tuple | None]) -> None:
    """Watch the generated modules of :mod:`walkerlab.mechanics.codegen`: ``stem(name)``
    gets a module's readable name (without its hash) and returns ``(key, message)`` for
    the modules to announce, or ``None``."""
    def predicate(func):
        match = _GENERATED.match(getattr(func, "__module__", "") or "")
        return match is not None and stem(match["stem"]) is not None

    _watched.append((predicate, None, stem))


class _Listener(_event.Listener):
    def on_start(self, ev):
        if not _watched:
            return
        func = getattr(ev.data.get("dispatcher"), "py_func", None)
        if func is None:
            return
        for predicate, key, message in _watched:
            try:
                hit = predicate(func)
            except Exception:           # a notice must never break a compilation
                continue
            if hit:
                if key is None:         # watch_generated: the key and message from the name
                    key, message = message(_GENERATED.match(func.__module__)["stem"])
                notice(key, message)
                return

    def on_end(self, ev):
        """Nothing to announce when a compilation ends (numba's Listener requires the hook)."""


_event.register("numba:compile", _Listener())
