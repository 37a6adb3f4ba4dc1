"""The book pipeline on a small book made in a temporary folder: a good notebook renders and
passes the Chromium check; a failing notebook fails both nbmake and the book build; the
Chromium check fails on untypeset math and on a missing image."""

import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _load(name):
    spec = importlib.util.spec_from_file_location(name, REPO / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


stage_book = _load("stage_book")
check_book = _load("check_book")

needs_chromium = pytest.mark.skipif(
    shutil.which("chromium") is None and not os.environ.get("WALKERLAB_REQUIRE_CHROMIUM"),
    reason="chromium missing (scripts/test installs it and then requires it)")


def _notebook(path, code):
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_markdown_cell(f"# {path.stem}\n\nInline math $a^2 + b^2$."),
                nbformat.v4.new_code_cell(code)]
    nb.metadata = {"kernelspec": {"name": "python3", "display_name": "Python 3",
                                  "language": "python"}}
    nbformat.write(nb, path)


def _small_book(root, notebooks):
    book = root / "book"
    book.mkdir()
    shutil.copy(REPO / "book" / "_config.yml", book)
    shutil.copytree(REPO / "book" / "_ext", book / "_ext")
    (book / "index.md").write_text("# Small book\n\nDisplay math:\n\n$$\\int_0^1 x\\,dx = 1/2$$\n")
    chapters = "".join(f"  - file: notebooks/{n}\n" for n in notebooks)
    (book / "_toc.yml").write_text(f"format: jb-book\nroot: index\nchapters:\n{chapters}")
    return book


def _build(src, out):
    return subprocess.run([str(BIN / "jupyter-book"), "build", "-W", "-n", "--keep-going",
                           str(src), "--path-output", str(out)],
                          capture_output=True, text=True, timeout=600)


@pytest.fixture()
def env(tmp_path, monkeypatch):
    monkeypatch.setenv("WALKERLAB_RESULTS", str(tmp_path / "results"))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    return tmp_path


@pytest.mark.slow
@needs_chromium
def test_good_notebook_renders_and_passes_the_chromium_check(env):
    nbs = env / "notebooks"
    nbs.mkdir()
    _notebook(nbs / "good.ipynb", "import matplotlib.pyplot as plt\nplt.plot([0, 1], [1, 0])\n"
                                  "plt.show()")
    # a notebook that writes a claim record under a real chapter's id
    _notebook(nbs / "02-normal-forms.ipynb",
              "from walkerbook.claims import ClaimRecorder, catalogue\n"
              "record = ClaimRecorder('02-normal-forms')\n"
              "for claim in catalogue('02-normal-forms'):\n"
              "    record.not_attempted(claim['id'], reason='written by the pipeline test')\n"
              "record.write()\nrecord")
    book = _small_book(env, ["good", "02-normal-forms"])
    shutil.copy(REPO / "book" / "scorecard.md", book)
    with open(book / "_toc.yml", "a") as toc:
        toc.write("  - file: scorecard\n")
    src = stage_book.stage(book, nbs, env / "src", "force")
    result = _build(src, env / "out")
    assert result.returncode == 0, result.stdout[-3000:] + result.stderr[-3000:]
    html = env / "out" / "_build" / "html"
    report = check_book.check(html)
    assert set(report) >= {"index.html", "notebooks/good.html"}
    assert report == {page: [] for page in report}
    assert "tag_hide-input" in (html / "notebooks" / "good.html").read_text()  # code folded
    # the scorecard is read after the notebooks, so it shows the record written in this build
    assert "written by the pipeline test" in (html / "scorecard.html").read_text()


def test_staging_folds_every_code_cell_behind_a_toggle_unless_told_otherwise(tmp_path):
    nbs = tmp_path / "notebooks"
    nbs.mkdir()
    _notebook(nbs / "a.ipynb", "x = 1")
    nb = json.loads((nbs / "a.ipynb").read_text())
    nb["cells"].append({"cell_type": "code", "execution_count": None, "id": "shown",
                        "metadata": {"tags": ["remove-input"]}, "outputs": [], "source": "y = 2"})
    nb["cells"].append({"cell_type": "markdown", "id": "text", "metadata": {}, "source": "Text"})
    (nbs / "a.ipynb").write_text(json.dumps(nb))
    src = stage_book.stage(_small_book(tmp_path, ["a"]), nbs, tmp_path / "src", "off")
    staged = json.loads((src / "notebooks" / "a.ipynb").read_text())
    tags = [c["metadata"].get("tags") for c in staged["cells"]]
    assert tags == [None, ["hide-input"], ["remove-input"], None]
    assert "tags" not in json.loads((nbs / "a.ipynb").read_text())["cells"][1]["metadata"]


def test_scorecard_page_is_read_last():
    sys.path.insert(0, str(REPO / "book" / "_ext"))
    try:
        import walkerlab_book
    finally:
        sys.path.pop(0)
    docs = ["api", "scorecard", "intro", "notebooks/01"]
    walkerlab_book._read_scorecard_last(None, None, docs)
    assert docs == ["api", "intro", "notebooks/01", "scorecard"]


@pytest.mark.slow
def test_failing_notebook_fails_nbmake_and_the_book_build(env):
    nbs = env / "notebooks"
    nbs.mkdir()
    _notebook(nbs / "bad.ipynb", "raise RuntimeError('deliberate failure')")
    nbmake = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                             "--nbmake", str(nbs / "bad.ipynb")],
                            capture_output=True, text=True, timeout=600, cwd=env)
    assert nbmake.returncode != 0
    assert "deliberate failure" in nbmake.stdout
    src = stage_book.stage(_small_book(env, ["bad"]), nbs, env / "src", "force")
    build = _build(src, env / "out")
    assert build.returncode != 0
    assert "bad" in build.stdout + build.stderr


@needs_chromium
def test_chromium_check_fails_on_untypeset_math_and_missing_images(tmp_path):
    (tmp_path / "index.html").write_text(
        "<html><body><p>Euler: <span class=\"math notranslate nohighlight\">\\(e^{i\\pi}+1=0"
        "\\)</span></p></body></html>")
    (tmp_path / "figure.html").write_text(
        "<html><body><img src=\"_images/missing.png\" alt=\"figure\"></body></html>")
    (tmp_path / "error.html").write_text(
        "<html><body><div class=\"output traceback highlight-ipythontb\">"
        "<pre>Traceback (most recent call last)</pre></div></body></html>")
    report = check_book.check(tmp_path)
    assert any("not typeset" in f for f in report["index.html"])
    assert any("did not load" in f for f in report["figure.html"])
    assert report["error.html"]
    assert check_book.main([str(tmp_path)]) == 1


kernel_start_failures = _load("kernel_start_failures").kernel_start_failures

_KERNEL_DIED = """__________ /x/build/book-src/notebooks/02-a.ipynb ___________
[gw0] linux -- Python 3.11.7
NBMAKE INTERNAL ERROR
Kernel died before replying to kernel_info
"""
_CELL_ERROR = """__________ /x/build/book-src/notebooks/03-b.ipynb ___________
[gw1] linux -- Python 3.11.7
---------------------------------------------------------------------------
RuntimeError: a claim check failed
"""


def test_only_notebooks_whose_kernel_never_started_are_run_again():
    died = "FAILED build/book-src/notebooks/02-a.ipynb::02-a.ipynb"
    cell = "FAILED build/book-src/notebooks/03-b.ipynb::03-b.ipynb"
    assert kernel_start_failures(_KERNEL_DIED + died) == ["build/book-src/notebooks/02-a.ipynb"]
    assert kernel_start_failures(_CELL_ERROR + cell) == []
    assert kernel_start_failures(_KERNEL_DIED + _CELL_ERROR + died + "\n" + cell) == []
    assert kernel_start_failures("9 passed in 200 s") == []


def test_with_no_notebook_to_run_again_nothing_is_printed(tmp_path, capsys):
    # scripts/test reads each printed line as a notebook to run again: an empty line would be
    # one named "", i.e. every notebook of the repository, executed in place
    log = tmp_path / "nbmake.log"
    log.write_text(_CELL_ERROR + "FAILED build/book-src/notebooks/03-b.ipynb::03-b.ipynb")
    assert _load("kernel_start_failures").main([str(log)]) == 1
    assert capsys.readouterr().out == ""
