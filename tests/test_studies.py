"""Every chapter's cached studies: each one's result is stored for the current code and data,
and data/cache holds nothing that no current study reads."""

import importlib
import json
import subprocess
import sys

import pytest

import walkerlab.studies as studies_pkg
from walkerlab.studies import (MODULES, constants_of, library_digest, normalised_code,
                               source_digest, stale_results, stored_paths, study_key)

STUDIES = [(module, name) for module in MODULES for name in stored_paths(module)]


@pytest.mark.parametrize("module, name", STUDIES, ids=[name for _, name in STUDIES])
def test_every_study_is_stored_for_the_current_code_and_data(module, name):
    assert stored_paths(module)[name].is_file(), (
        f"{name} is not stored for the current code; run "
        f".venv/bin/python -m walkerlab.studies.{module} {name}")


def test_no_stale_study_results_are_kept():
    stale = stale_results()
    assert not stale, (f"stale cached results {[p.name for p in stale]}: they belong to older "
                       "code and are never read; delete them with "
                       ".venv/bin/python -m walkerlab.studies --prune")


def test_stale_results_finds_a_result_of_older_code(tmp_path):
    (module, name), *_ = STUDIES
    current = stored_paths(module)[name]
    (tmp_path / current.name).write_text("{}")
    old = tmp_path / f"{name}-0000000000000000.json"
    old.write_text("{}")
    (tmp_path / "unrelated-0000000000000000.json").write_text("{}")
    assert stale_results(tmp_path) == [old]


def _package_copy(tmp_path):
    """A small package tree: numerics modules, a data file, a plotting module, the claims
    catalogue and a study module."""
    root = tmp_path / "walkerlab"
    for rel in ("hybrid/integrate.py", "models/walker_kernels_template.py", "viz.py",
                "studies/paper1.py", "gaits.py", "models/table.csv", "claims_catalogue.json"):
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(f'"""{rel}"""\n# a comment\ndef f(x):\n    return x\n')
    return root


@pytest.mark.parametrize("rel, counts", [("hybrid/integrate.py", True),
                                         ("models/walker_kernels_template.py", True),
                                         ("gaits.py", True), ("models/table.csv", True),
                                         ("viz.py", False), ("studies/paper1.py", False),
                                         ("claims_catalogue.json", False)])
def test_the_library_digest_covers_every_numerics_file(tmp_path, rel, counts):
    root = _package_copy(tmp_path)
    before = source_digest(root)
    (root / rel).write_text((root / rel).read_text() + "x = 1\n")
    assert (source_digest(root) != before) == counts


@pytest.mark.parametrize("edit", [
    lambda t: t.replace('"""hybrid/integrate.py"""', '"""Another docstring."""'),
    lambda t: t.replace("# a comment", "# another comment\n\n"),
    lambda t: t.replace("    return x", '    """f\'s docstring"""\n    return x'),
    lambda t: t.replace("\n", "\r\n")])
def test_documentation_and_layout_are_not_part_of_the_library_digest(tmp_path, edit):
    root = _package_copy(tmp_path)
    before = source_digest(root)
    path = root / "hybrid/integrate.py"
    path.write_bytes(edit(path.read_text()).encode())
    assert source_digest(root) == before
    path.write_text(path.read_text().replace("return x", "return -x"))
    assert source_digest(root) != before


def test_the_library_digest_skips_broken_links_and_normalises_data_line_ends(tmp_path):
    root = _package_copy(tmp_path)
    before = source_digest(root)
    (root / "models/gone.csv").symlink_to(root / "models/missing.csv")
    for junk in ("models/.walker.py.swp", "models/walker.py~", ".ipynb_checkpoints/a.py",
                 "hybrid/__pycache__/integrate.cpython-312.pyc"):
        (root / junk).parent.mkdir(parents=True, exist_ok=True)
        (root / junk).write_text("not part of the library\n")
    table = root / "models/table.csv"
    table.write_bytes(table.read_bytes().replace(b"\n", b"\r\n"))
    assert source_digest(root) == before


def test_the_library_digest_holds_the_versions_of_python_and_the_numerical_packages(
        monkeypatch):
    versions = studies_pkg.dependency_versions()
    assert set(versions) == {"python", "numpy", "scipy", "sympy", "numba", "llvmlite"}
    assert all(versions.values())
    before = library_digest.__wrapped__()
    assert before == library_digest()
    monkeypatch.setattr(studies_pkg, "dependency_versions", lambda: dict(versions, numba="0"))
    assert library_digest.__wrapped__() != before


def test_a_study_digest_ignores_docstrings_and_comments_but_not_code():
    documented = 'def f(x):\n    """A docstring."""\n    return x + 1\n'
    bare = "def f(x):\n    return x + 1  # a comment\n"
    assert normalised_code(documented) == normalised_code("    " + bare.replace("\n", "\n    "))
    assert normalised_code(documented) != normalised_code(bare.replace("x + 1", "x + 2"))
    assert normalised_code('s = """text"""\n') != normalised_code('s = """other"""\n')
    method = '    def f(self):\n        s = """a\nflush-left line"""\n        return s\n'
    assert normalised_code(method) != normalised_code(method.replace("flush", "other"))


def test_a_module_that_does_not_parse_is_named(tmp_path):
    root = _package_copy(tmp_path)
    (root / "hybrid/broken.py").write_text("def f(:\n")
    with pytest.raises(SyntaxError, match="broken.py does not parse"):
        source_digest(root)


@pytest.mark.parametrize("module, name", STUDIES, ids=[name for _, name in STUDIES])
def test_every_stored_result_was_computed_by_the_current_library(module, name):
    stored = json.loads(stored_paths(module)[name].read_text())
    assert stored["_inputs"]["_library"] == library_digest(), (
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
    ("paper1", "paper1-grazing-variants", "paper1", "paper1-soft-knee-grazing"),
    ("paper1", "paper1-quasiperiodic", "paper1", "paper1-neimark-sacker-hip"),
    ("paper1", "paper1-limping-neimark-sacker", "paper1", "paper1-limping-branch"),
    ("paper2", "paper2-asymmetric-gait", "paper2", "paper2-asymmetric-normal-form"),
    ("paper6", "paper6-gain-A", "paper1", "paper1-symmetric-branches"),
    ("paper7", "paper7-unstable", "paper1", "paper1-symmetric-branches")])
def test_a_study_key_follows_the_inputs_of_the_studies_it_loads(monkeypatch, module, name,
                                                                 upstream_module, upstream):
    mod = importlib.import_module(f"walkerlab.studies.{module}")
    up = importlib.import_module(f"walkerlab.studies.{upstream_module}")
    before = study_key(mod.STUDIES, mod._inputs_digest, name)
    fn, inputs = up.STUDIES[upstream]
    monkeypatch.setitem(up.STUDIES, upstream, (fn, dict(inputs, changed=1)))
    assert study_key(mod.STUDIES, mod._inputs_digest, name) != before


def test_the_library_digest_is_fixed_when_the_studies_are_imported():
    code = ("import walkerlab.studies as s; i = s.library_digest.cache_info(); "
            "print(i.currsize, i.hits)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["1", "0"]          # computed once at import, before any study asked
