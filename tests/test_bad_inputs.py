"""Bad inputs a new user would try (``tests/bad_inputs.py``): each raises a typed error whose
message says what to change, within a time limit (nothing hangs); and failures that used to
pass silently or mislead: a tangential touch of a section, a kernel defined where numba
cannot cache it."""

import math
import re
import subprocess
import sys

import numpy as np
import pytest

import walkerlab as wl
from walkerlab import kernels as K

from bad_inputs import TRIES


@pytest.mark.timeout(120)
@pytest.mark.parametrize("attempt", TRIES, ids=[t.name for t in TRIES])
def test_a_bad_input_raises_a_typed_error_that_says_what_to_change(attempt):
    with pytest.raises(attempt.error) as info:
        attempt.call()
    assert re.search(attempt.match, str(info.value)), str(info.value)


def test_the_catalogue_names_each_try_once():
    names = [t.name for t in TRIES]
    assert len(names) == len(set(names)) and len(names) >= 80


# ---- a section touched tangentially --------------------------------------------------------
@K.rhs_kernel
def _oscillator(x, s, p, out):
    out[0] = x[1]
    out[1] = -x[0]


@K.events_kernel
def _level(x, s, p, out):
    out[0] = x[0] - p[0]


@K.reset_kernel
def _keep(i, x, s, p, xo, so):
    xo[0] = x[0]
    xo[1] = x[1]


def _oscillator_map(level):
    system = wl.HybridSystem("oscillator", ("x", "v"), {"level": level},
                             [wl.Event("up", +1, "x passes level upwards")],
                             _oscillator, _level, _keep)
    return wl.PoincareMap(system, "up", t_max=10.0)


def test_a_section_touched_tangentially_is_reported_as_such():
    # amplitude 1, level just above it: x(t) = sin t comes within 1e-9 of the level
    with pytest.raises(wl.SectionError, match="touched the section tangentially") as info:
        _oscillator_map(1.0 + 1e-9).evaluate([0.0, 1.0])
    assert "t = 1.5708" in str(info.value)
    with pytest.raises(wl.SectionError, match="did not return to it"):
        _oscillator_map(2.0).evaluate([0.0, 1.0])               # far above: never reached


def test_a_kernel_defined_without_a_source_file_compiles_without_the_cache():
    code = """
import walkerlab as wl
from walkerlab import kernels as K
@K.rhs_kernel
def rhs(x, s, p, out):
    out[0] = x[1]; out[1] = -p[0]
@K.events_kernel
def ev(x, s, p, out):
    out[0] = x[0]
@K.reset_kernel
def reset(i, x, s, p, xo, so):
    xo[0] = x[0]; xo[1] = -0.5 * x[1]
ball = wl.HybridSystem("ball", ("y", "v"), {"g": 9.81}, [wl.Event("floor", -1)], rhs, ev, reset)
print(wl.integrate(ball, [1.0, 0.0], 1.0).occurrences["floor"])
"""
    out = subprocess.run([sys.executable, "-"], input=code, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "2"


@K.rhs_kernel
def _reciprocal(x, s, p, out):
    out[0] = 1.0 / (x[0] - 1.0)             # numba raises at x = 1 (numpy would give inf)


def test_a_kernel_dividing_by_zero_is_a_typed_error_that_names_the_model():
    system = wl.HybridSystem("reciprocal", ("x",), {}, [wl.Event("never", +1)],
                             _reciprocal, _never, _keep_one)
    with pytest.raises(wl.NonFiniteStateError, match="'reciprocal': a division by zero"):
        wl.integrate(system, [1.0], 1.0)


@K.events_kernel
def _never(x, s, p, out):
    out[0] = -1.0


@K.reset_kernel
def _keep_one(i, x, s, p, xo, so):
    xo[0] = x[0]
