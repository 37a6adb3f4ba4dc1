"""walkerlab as a user gets it: a wheel built from the checkout, installed into an empty
environment outside the checkout, loads a stored gait and walks one stride; the wheel holds
the library alone (not the book's machinery)."""

import json
import subprocess
import sys
import sysconfig
import venv
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

#: run in the new environment, from a folder outside the checkout
STRIDE = """
import json, sys
import numpy as np
import walkerlab as wl
from walkerlab.walkers import load_gait
try:
    import walkerbook
except ImportError:
    book = None
else:
    book = walkerbook.__file__
gait = load_gait("2d_symmetric")
half = gait.map()                    # the half map of the 2D walker's symmetric gait
z = np.array(gait.x)[half.free]
image = half(z)
print(json.dumps({"walkerlab": wl.__file__, "walkerbook": book,
                  "residual": float(np.max(np.abs(image - z)))}))
"""


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "-q", "-w", str(out), str(REPO)], check=True, cwd=out)
    wheels = list(out.glob("walkerlab-*.whl"))
    assert len(wheels) == 1
    return wheels[0]


def test_the_wheel_holds_the_library_with_its_data_and_not_the_book(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    assert not [n for n in names if n.startswith("walkerbook")]
    assert "walkerlab/walkers/data/2d_symmetric.json" in names
    assert "walkerlab/walkers/templates/kernels.py" in names
    assert not [n for n in names if n.startswith(("data/", "tests/", "notebooks/"))]


@pytest.mark.slow
def test_an_installed_wheel_loads_a_stored_gait_and_walks_a_stride(wheel, tmp_path):
    env_dir = tmp_path / "env"
    venv.create(env_dir, with_pip=False, system_site_packages=False)
    py = env_dir / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          capture_output=True, text=True, check=True).stdout.strip()
    # the library from the wheel alone; its dependencies from this environment's packages
    # (a plain path entry: this environment's .pth files, e.g. the checkout's editable
    # install, are not read from there)
    with zipfile.ZipFile(wheel) as zf:
        zf.extractall(site)
    (Path(site) / "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {"PATH": "/usr/bin:/bin", "HOME": str(tmp_path), "PYTHONHASHSEED": "0",
           "WALKERLAB_BUILD_DIR": str(tmp_path / "build"),
           "NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")}
    out = subprocess.run([str(py), "-c", STRIDE], capture_output=True, text=True, cwd=work,
                         env=env, timeout=900)
    assert out.returncode == 0, out.stderr[-3000:]
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result["walkerlab"].startswith(site)
    assert result["walkerbook"] is None
    assert result["residual"] < 1e-8            # the stored gait is a fixed point
