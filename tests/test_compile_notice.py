"""The first-run notice (walkerlab.compile_notice): one line on stderr when numba compiles a
watched function (a cold cache), nothing when it loads it from its cache (a warm one), and
nothing when silenced.

The mechanism is tested on a small jitted module of its own, in fresh processes with their
own numba cache (compiling the integrator itself cold takes about a minute)."""

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"

MODULE = textwrap.dedent('''
    import numba

    @numba.njit(cache=True)
    def twice(x):
        return 2.0 * x
''')

# compile_notice.py loaded on its own (standard library and numba only), so that the test
# does not import (and compile) the whole library
SCRIPT = textwrap.dedent('''
    import importlib.util, sys
    spec = importlib.util.spec_from_file_location("compile_notice", sys.argv[2])
    compile_notice = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(compile_notice)
    compile_notice.watch(lambda f: f.__name__ == "twice", "tiny", "compiling twice (test)")
    sys.path.insert(0, sys.argv[1])
    import tinymod
    print(tinymod.twice(1.5))
''')


def _run(folder: Path, cache: Path, **env):
    environ = dict(os.environ, NUMBA_CACHE_DIR=str(cache))
    environ.pop("WALKERLAB_COMPILE_NOTICE", None)
    environ.update(env)
    out = subprocess.run([sys.executable, "-c", SCRIPT, str(folder),
                          str(SRC / "walkerlab" / "compile_notice.py")], env=environ,
                         capture_output=True, text=True, timeout=120, check=True)
    assert out.stdout.strip() == "3.0"
    return [line for line in out.stderr.splitlines() if line.startswith("walkerlab:")]


@pytest.fixture
def tiny(tmp_path):
    folder = tmp_path / "mod"
    folder.mkdir()
    (folder / "tinymod.py").write_text(MODULE)
    return folder, tmp_path / "numba-cache"


def test_notice_on_cold_cache_only(tiny):
    folder, cache = tiny
    assert _run(folder, cache) == ["walkerlab: compiling twice (test)"]    # cold: compiles
    assert _run(folder, cache) == []                                         # warm: loads


def test_notice_silenced(tiny):
    folder, cache = tiny
    assert _run(folder, cache, WALKERLAB_COMPILE_NOTICE="0") == []


def test_notice_once_per_key(capsys):
    from walkerlab import compile_notice
    compile_notice.set_enabled(True)
    try:
        assert compile_notice.notice("test-key", "hello")
        assert not compile_notice.notice("test-key", "hello")
    finally:
        compile_notice.set_enabled(None)
    assert capsys.readouterr().err == "walkerlab: hello\n"


def test_engine_and_walkers_are_watched():
    """The integrator core and the walkers' generated modules are announced."""
    from walkerlab import compile_notice
    from walkerlab.hybrid import engine
    from walkerlab.walkers import model

    loop_core = engine.loop.integrate_core.py_func
    assert any(key == "engine" and predicate(loop_core)
               for predicate, key, _ in compile_notice._watched)
    assert "about" in engine.COMPILE_MESSAGE
    assert model._generated_notice("walker_2d_kernels")[0] == "walker-2d"
    assert model._generated_notice("walker_3d_jacobians")[0] == "walker-3d"
    assert model._generated_notice("unrelated_module") is None
