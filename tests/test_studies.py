"""Every chapter's cached studies: each one's result is stored for the current code and data,
and data/cache holds nothing that no current study reads."""

import importlib
import json
import subprocess
import sys

import pytest

import walkerbook.studies as studies_pkg
from walkerbook.studies import (MODULES, closure_digest, constants_of, library_digest,
                                normalised_code, stale_results, stored_paths, study_key)

STUDIES = [(module, name) for module in MODULES for name in stored_paths(module)]


@pytest.mark.parametrize("module, name", STUDIES, ids=[name for _, name in STUDIES])
def test_every_study_is_stored_for_the_current_code_and_data(module, name):
    assert stored_paths(module)[name].is_file(), (
        f"{name} is not stored for the current code; run "
        f".venv/bin/python -m walkerbook.studies.{module} {name}")


def test_no_stale_study_results_are_kept():
    stale = stale_results()
    assert not stale, (f"stale cached results {[p.name for p in stale]}: they belong to older "
                       "code and are never read; delete them with "
                       ".venv/bin/python -m walkerbook.studies --prune")


def test_stale_results_finds_a_result_of_older_code(tmp_path):
    (module, name), *_ = STUDIES
    current = stored_paths(module)[name]
    (tmp_path / current.name).write_text("{}")
    old = tmp_path / f"{name}-0000000000000000.json"
    old.write_text("{}")
    (tmp_path / "unrelated-0000000000000000.json").write_text("{}")
    assert stale_results(tmp_path) == [old]


def test_a_chapter_depends_on_the_library_code_it_imports_and_no_other():
    vdp = studies_pkg.import_closure("walkerbook.studies.ch03_quasiperiodic")
    walking = studies_pkg.import_closure("walkerbook.studies.ch01_transitions")
    assert {"walkerlab.models.impact_oscillator", "walkerlab.hybrid.integrate"} <= vdp
    assert not any(m.startswith("walkerlab.walkers") for m in vdp)
    assert {"walkerlab.walkers.model", "walkerlab.walkers.equations",
            "walkerlab.mechanics.codegen"} <= walking
    for closure in (vdp, walking):      # plotting and the package's re-exports compute nothing
        assert not {"walkerlab", "walkerlab.viz", "walkerlab.conformance"} & closure


_PACKAGE = {
    "__init__.py": '"""A package."""\nfrom .b import f\nfrom .c import g\n',
    "a.py": ('"""Module a."""\nimport digestpkg as d\nfrom digestpkg import f\n\n\n'
             "def run(x):\n    return f(x) + d.e.h(x)\n"),
    "b.py": '"""Module b."""\n# a comment\ndef f(x):\n    return x\n',
    "c.py": '"""Module c: not used by a."""\ndef g(x):\n    return x\n',
    "e.py": '"""Module e."""\ndef h(x):\n    return 2 * x\n',
    "templates/t.py": "X = 1\n",
    "data/table.csv": "1,2\n",
}


@pytest.fixture
def package(tmp_path, monkeypatch):
    """A small library package ``digestpkg`` on the path, hashed as the library."""
    root = tmp_path / "digestpkg"
    for rel, text in _PACKAGE.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    monkeypatch.syspath_prepend(str(tmp_path))
    for name in [m for m in sys.modules if m.split(".")[0] == "digestpkg"]:
        monkeypatch.delitem(sys.modules, name)     # an earlier test's copy of the package
    monkeypatch.setattr(studies_pkg, "LIBRARY", "digestpkg")
    studies_pkg._parsed.cache_clear()
    studies_pkg._source_file.cache_clear()
    yield root
    studies_pkg._parsed.cache_clear()
    studies_pkg._source_file.cache_clear()


def _digest():
    studies_pkg._parsed.cache_clear()
    return closure_digest(studies_pkg.import_closure("digestpkg.a"))


def test_the_closure_resolves_re_exports_and_attribute_chains(package):
    assert studies_pkg.import_closure("digestpkg.a") == {"digestpkg.a", "digestpkg.b",
                                                         "digestpkg.e"}


@pytest.mark.parametrize("rel, counts", [("b.py", True), ("e.py", True), ("a.py", True),
                                         ("templates/t.py", True), ("data/table.csv", True),
                                         ("c.py", False), ("__init__.py", False)])
def test_the_digest_covers_the_code_a_module_runs_and_its_package_data(package, rel, counts):
    before = _digest()
    (package / rel).write_text((package / rel).read_text() + "x = 1\n")
    assert (_digest() != before) == counts


@pytest.mark.parametrize("edit", [
    lambda t: t.replace('"""Module b."""', '"""Another docstring."""'),
    lambda t: t.replace("# a comment", "# another comment\n\n"),
    lambda t: t.replace("    return x", '    """f\'s docstring"""\n    return x'),
    lambda t: t.replace("\n", "\r\n")])
def test_documentation_and_layout_are_not_part_of_the_digest(package, edit):
    before = _digest()
    path = package / "b.py"
    path.write_bytes(edit(path.read_text()).encode())
    assert _digest() == before
    path.write_text(path.read_text().replace("return x", "return -x"))
    assert _digest() != before


def test_the_digest_skips_junk_in_data_folders_and_normalises_line_ends(package):
    before = _digest()
    (package / "data/gone.csv").symlink_to(package / "data/missing.csv")
    for junk in ("data/.table.csv.swp", "data/table.csv~", "templates/__pycache__/t.pyc"):
        (package / junk).parent.mkdir(parents=True, exist_ok=True)
        (package / junk).write_text("not part of the library\n")
    table = package / "data/table.csv"
    table.write_bytes(table.read_bytes().replace(b"\n", b"\r\n"))
    assert _digest() == before


def test_the_library_digest_holds_the_versions_of_python_and_the_numerical_packages(
        monkeypatch):
    versions = studies_pkg.dependency_versions()
    assert set(versions) == {"python", "numpy", "scipy", "sympy", "numba", "llvmlite"}
    assert all(versions.values())
    before = library_digest.__wrapped__("ch03_quasiperiodic")
    assert before == library_digest("ch03_quasiperiodic")
    monkeypatch.setattr(studies_pkg, "dependency_versions", lambda: dict(versions, numba="0"))
    assert library_digest.__wrapped__("ch03_quasiperiodic") != before


def test_a_study_digest_ignores_docstrings_and_comments_but_not_code():
    documented = 'def f(x):\n    """A docstring."""\n    return x + 1\n'
    bare = "def f(x):\n    return x + 1  # a comment\n"
    assert normalised_code(documented) == normalised_code("    " + bare.replace("\n", "\n    "))
    assert normalised_code(documented) != normalised_code(bare.replace("x + 1", "x + 2"))
    assert normalised_code('s = """text"""\n') != normalised_code('s = """other"""\n')
    method = '    def f(self):\n        s = """a\nflush-left line"""\n        return s\n'
    assert normalised_code(method) != normalised_code(method.replace("flush", "other"))


def test_a_module_that_does_not_parse_is_named(package):
    (package / "b.py").write_text("def f(:\n")
    with pytest.raises(SyntaxError, match="b.py does not parse"):
        _digest()


@pytest.mark.parametrize("module, name", STUDIES, ids=[name for _, name in STUDIES])
def test_every_stored_result_was_computed_by_the_current_library(module, name):
    stored = json.loads(stored_paths(module)[name].read_text())
    assert stored["_inputs"]["_library"] == library_digest(module), (
        f"{name} was stored by another version of the library's numerics")


LIMIT = 3
TABLE = {"a": (1, 2)}


def _uses_constants(x=LIMIT):
    return [x + LIMIT for _ in TABLE]


def test_constants_of_follows_the_values_a_function_names(monkeypatch):
    before = constants_of(_uses_constants)
    assert '"LIMIT": "3"' in before and "TABLE" in before
    monkeypatch.setitem(globals(), "TABLE", {"a": (1, 3)})
    assert constants_of(_uses_constants) != before


HOOK = {"f": len}


def _uses_a_table_of_functions():
    return HOOK["f"]


def test_constants_of_refuses_a_constant_it_cannot_hash():
    with pytest.raises(TypeError, match="HOOK used by _uses_a_table_of_functions"):
        constants_of(_uses_a_table_of_functions)


@pytest.mark.parametrize("module, name, upstream_module, upstream", [
    ("ch01_transitions", "paper1-grazing-variants", "ch01_transitions", "paper1-soft-knee-grazing"),
    ("ch01_transitions", "paper1-quasiperiodic", "ch01_transitions", "paper1-neimark-sacker-hip"),
    ("ch01_transitions", "paper1-limping-neimark-sacker", "ch01_transitions",
     "paper1-limping-branch"),
    ("ch02_normal_forms", "paper2-asymmetric-gait", "ch02_normal_forms",
     "paper2-asymmetric-normal-form"),
    ("ch05_gait_control", "paper6-gain-A", "ch01_transitions", "paper1-symmetric-branches"),
    ("ch06_musculoskeletal", "paper7-unstable", "ch01_transitions", "paper1-symmetric-branches")])
def test_a_study_key_follows_the_inputs_of_the_studies_it_loads(monkeypatch, module, name,
                                                                 upstream_module, upstream):
    mod = importlib.import_module(f"walkerbook.studies.{module}")
    up = importlib.import_module(f"walkerbook.studies.{upstream_module}")
    before = study_key(mod.STUDIES, mod._inputs_digest, name)
    fn, inputs = up.STUDIES[upstream]
    monkeypatch.setitem(up.STUDIES, upstream, (fn, dict(inputs, changed=1)))
    assert study_key(mod.STUDIES, mod._inputs_digest, name) != before


def test_the_library_digest_is_fixed_when_the_studies_are_imported():
    code = ("import walkerbook.studies as s; i = s.library_digest.cache_info(); "
            "print(i.currsize, i.hits)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == [str(len(MODULES)), "0"]   # once per chapter at import, before any study asked


def test_the_recompute_runs_a_study_after_those_it_loads_and_the_long_chains_first():
    from walkerbook.studies.__main__ import _critical_paths
    plan = {"up": ("m", (), 10.0), "down": ("m", ("up",), 100.0), "alone": ("m", (), 50.0),
            "tail": ("m", ("down",), 5.0)}
    assert _critical_paths(plan) == {"up": 115.0, "down": 105.0, "alone": 50.0, "tail": 5.0}
