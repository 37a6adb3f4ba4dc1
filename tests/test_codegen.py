"""Code generation: CSE'd numba source from sympy, cached on disk by a hash of its key."""

import numpy as np
import sympy as sp

from walkerlab.mechanics.codegen import GeneratedFunction, generate_source, load_cached_module


def test_generated_function_evaluates_the_expressions(tmp_path, monkeypatch):
    monkeypatch.setenv("WALKERLAB_GENERATED_DIR", str(tmp_path))
    a, b = sp.symbols("a b", real=True)
    exprs = sp.Matrix([sp.sin(a) * b ** 2 + sp.sin(a), sp.cos(a * b) ** 3])
    fn = GeneratedFunction("f", [("x", [a, b])], [("out", exprs)], "test function")
    calls = []

    def build():
        calls.append(1)
        return generate_source([fn], "test module", {"N": 2})
    mod, seconds, cached = load_cached_module("cg_test", "key-1", build)
    assert not cached and calls == [1] and mod.N == 2
    out = np.empty(2)
    mod.f(np.array([0.3, 2.0]), out)
    assert np.allclose(out, [np.sin(0.3) * 5.0, np.cos(0.6) ** 3])
    _, _, cached_again = load_cached_module("cg_test", "key-1", build)
    assert cached_again and calls == [1]                  # the same key: from the cache
    load_cached_module("cg_test", "key-2", build)
    assert calls == [1, 1]                                 # a new key: generated again
    assert len(list(tmp_path.glob("cg_test_*.py"))) == 2


def test_an_edited_generated_module_is_refused_with_its_file_named(tmp_path, monkeypatch):
    import pytest

    from walkerlab.errors import ModelError
    monkeypatch.setenv("WALKERLAB_GENERATED_DIR", str(tmp_path))
    source = generate_source([], "an empty module", {"N": 3})
    load_cached_module("cg_edit", "key", lambda: source)
    (path,) = tmp_path.glob("cg_edit_*.py")
    assert path.read_text().startswith("# walkerlab-source-sha256: ")
    path.write_text(path.read_text().replace("N = 3", "N = 4"))
    monkeypatch.delitem(__import__("sys").modules, path.stem)      # a new process
    with pytest.raises(ModelError, match="does not match its digest") as info:
        load_cached_module("cg_edit", "key", lambda: source)
    assert str(path) in str(info.value)
