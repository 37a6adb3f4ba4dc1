"""numba's on-disk cache of the engine follows the engine's sources (numba issue #1833: a
cached function does not notice a change to a jitted function it calls from another file),
and the engine's duplicate of walkerlab.numerics.FD_REL stays what it is."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

from walkerlab import numerics
from walkerlab.hybrid import engine
from walkerlab.hybrid.engine import cache_guard, fd, loop

#: a caller in one file of a package, its helper in another
HELPER = "import numba as nb\n\n\n@nb.njit(cache=True)\ndef scale():\n    return 1.0\n"
CALLER = ("import numba as nb\n\nfrom .helper import scale\n\n\n@nb.njit(cache=True)\n"
          "def run(x):\n    return scale() * x\n")
#: the package's __init__: the guard (when TOY_GUARD=1) before anything compiles
INIT = """import os
from pathlib import Path

from . import cache_guard

dropped = []
if os.environ.get("TOY_GUARD") == "1":
    dropped = cache_guard.drop_stale_cache(sorted(Path(__file__).parent.glob("*.py")))

from .caller import run  # noqa: E402
"""
PROBE = """import json
import toy
result = toy.run(2.0)
print(json.dumps(dict(result=result, dropped=len(toy.dropped),
                      hits=sum(toy.run.stats.cache_hits.values()),
                      misses=sum(toy.run.stats.cache_misses.values()))))
"""


def _run_toy(root: Path, guard: bool) -> dict:
    env = dict(os.environ, PYTHONPATH=str(root), NUMBA_CACHE_DIR=str(root / "cache"),
               TOY_GUARD="1" if guard else "0")
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, cwd=root, check=True,
                         capture_output=True, text=True)
    return json.loads(out.stdout.splitlines()[-1])


def test_a_helper_changed_in_another_file_reaches_the_cached_caller(tmp_path):
    pkg = tmp_path / "toy"
    pkg.mkdir()
    shutil.copy(cache_guard.__file__, pkg / "cache_guard.py")
    (pkg / "helper.py").write_text(HELPER)
    (pkg / "caller.py").write_text(CALLER)
    (pkg / "__init__.py").write_text(INIT)
    first = _run_toy(tmp_path, guard=True)               # compiles and caches
    assert first["result"] == 2.0 and first["misses"] == 1
    again = _run_toy(tmp_path, guard=True)               # unchanged: from the cache
    assert again == dict(result=2.0, dropped=0, hits=1, misses=0)
    helper = pkg / "helper.py"
    helper.write_text(HELPER.replace("1.0", "3.0"))
    stamp = helper.stat()
    os.utime(helper, ns=(stamp.st_atime_ns, stamp.st_mtime_ns + 10**9))
    # numba alone (numba #1833): the caller's cache entry still holds the old helper
    assert _run_toy(tmp_path, guard=False) == dict(result=2.0, dropped=0, hits=1, misses=0)
    fresh = _run_toy(tmp_path, guard=True)               # the guard drops the stale entries
    assert fresh["result"] == 6.0 and fresh["dropped"] > 0 and fresh["misses"] == 1
    assert _run_toy(tmp_path, guard=True) == dict(result=6.0, dropped=0, hits=1, misses=0)


def test_the_engine_cache_is_stamped_with_all_the_engine_sources():
    sources = cache_guard.engine_sources()
    package = Path(engine.__file__).parent
    assert set(package.glob("*.py")) <= set(sources)
    assert {p.name for p in sources} >= {"loop.py", "guards.py", "_nrt.py", "kernels.py"}
    folder = cache_guard.cache_dir()
    assert folder == Path(loop.integrate_core._cache._cache_path)   # where numba caches it
    digest = (folder / cache_guard.STAMP_NAME).read_text().strip()
    assert digest == cache_guard.sources_digest(sources)
    assert cache_guard.drop_stale_cache() == []          # up to date: nothing dropped


def test_the_engine_finite_difference_step_is_walkerlab_numerics_step():
    eps = np.finfo(float).eps
    assert fd.FD_REL == np.cbrt(eps) == numerics.FD_REL
