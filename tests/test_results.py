"""Hash-keyed result cache: stored once per input, recomputed on request, no stale reuse."""

import json

import numpy as np
import pytest

from walkerlab.errors import WalkerlabError
from walkerlab.analysis.orbits import multipliers_of
from walkerbook.cache import StoredResultError, cache_path, cached
from walkerlab.io import stored_complex, to_jsonable



@pytest.fixture(autouse=True)
def _computing_allowed(monkeypatch):
    """These tests compute small results on purpose (a run with WALKERLAB_STORED_ONLY=1, as
    the book's, must not make them fail)."""
    monkeypatch.delenv("WALKERLAB_STORED_ONLY", raising=False)

def test_cached_computes_once_and_keys_on_inputs(tmp_path, monkeypatch):
    monkeypatch.delenv("WALKERLAB_RECOMPUTE", raising=False)
    calls = []

    def compute():
        calls.append(1)
        return {"value": np.arange(3), "c": 1 + 2j}
    a = cached("study", {"x": 1}, compute, folder=tmp_path)
    b = cached("study", {"x": 1}, compute, folder=tmp_path)
    assert len(calls) == 1 and a["_from_cache"] is False and b["_from_cache"] is True
    assert b["value"] == [0, 1, 2] and b["c"] == [1.0, 2.0]
    cached("study", {"x": 2}, compute, folder=tmp_path)          # other inputs, other file
    assert len(calls) == 2
    assert cache_path("study", {"x": 1}, tmp_path) != cache_path("study", {"x": 2}, tmp_path)
    monkeypatch.setenv("WALKERLAB_RECOMPUTE", "study")
    cached("study", {"x": 1}, compute, folder=tmp_path)
    assert len(calls) == 3
    assert not list(tmp_path.glob(".*.tmp"))


def test_corrupt_cache_file_raises_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.delenv("WALKERLAB_RECOMPUTE", raising=False)
    path = cache_path("broken", {}, tmp_path)
    path.write_text("{not json")
    with pytest.raises(WalkerlabError, match="WALKERLAB_RECOMPUTE=broken"):
        cached("broken", {}, lambda: {}, folder=tmp_path)


def _store_one(tmp_path, inputs=None):
    inputs = {"x": 1} if inputs is None else inputs
    cached("study", inputs, lambda: {"value": [0.5, float("nan")], "c": 1 + 2j},
           folder=tmp_path)
    return cache_path("study", inputs, tmp_path)


def test_a_stored_result_is_read_back_through_its_digest(tmp_path, monkeypatch):
    monkeypatch.delenv("WALKERLAB_RECOMPUTE", raising=False)
    path = _store_one(tmp_path)
    assert len(json.loads(path.read_text())["_digest"]) == 64
    again = cached("study", {"x": 1}, lambda: pytest.fail("recomputed"), folder=tmp_path)
    assert again["_from_cache"] and again["value"][0] == 0.5 and np.isnan(again["value"][1])


@pytest.mark.parametrize("damage, match", [
    (lambda d: {**d, "value": [0.25, d["value"][1]]}, "does not match its digest"),
    (lambda d: {}, "has no content digest"),
    (lambda d: {k: v for k, v in d.items() if k != "_digest"}, "has no content digest"),
])
def test_an_edited_or_emptied_stored_result_is_refused(tmp_path, monkeypatch, damage, match):
    monkeypatch.delenv("WALKERLAB_RECOMPUTE", raising=False)
    path = _store_one(tmp_path)
    path.write_text(json.dumps(damage(json.loads(path.read_text()))))
    with pytest.raises(StoredResultError, match=match) as info:
        cached("study", {"x": 1}, lambda: pytest.fail("recomputed"), folder=tmp_path)
    assert str(path) in str(info.value) and "--compute study" in str(info.value)


def test_a_stored_result_under_another_inputs_name_is_refused(tmp_path, monkeypatch):
    monkeypatch.delenv("WALKERLAB_RECOMPUTE", raising=False)
    path = _store_one(tmp_path)
    other = cache_path("study", {"x": 2}, tmp_path)
    other.write_text(path.read_text())                  # copied: right digest, wrong inputs
    with pytest.raises(StoredResultError, match="records other inputs"):
        cached("study", {"x": 2}, lambda: pytest.fail("recomputed"), folder=tmp_path)


def test_stored_complex_reads_back_what_to_jsonable_writes():
    values = np.array([[1 + 2j, -0.5 + 0j], [0j, 3 - 1e-17j]])
    stored = json.loads(json.dumps(to_jsonable(values)))
    back = stored_complex(stored)
    assert back.dtype == complex and back.shape == (2, 2)
    np.testing.assert_array_equal(back, values)


@pytest.mark.parametrize("stored", [[0.9, 0.5, 0.1], [0.9, 0.5], [[0.9], [0.5]]])
def test_stored_complex_refuses_plain_reals(stored):
    # a flat pair is refused too: two real multipliers would otherwise read as one complex
    with pytest.raises(WalkerlabError, match=r"\[re, im\] pairs"):
        stored_complex(stored)


def test_stored_complex_reads_a_single_number_as_a_list_of_one():
    assert stored_complex([[0.5, -1.0]]).tolist() == [0.5 - 1j]


def test_multipliers_are_complex_even_when_all_are_real():
    # numpy returns real eigenvalues for this matrix; stored results must have one form
    vals, vecs = multipliers_of(np.diag([0.5, -2.0, 1.0]))
    assert vals.dtype == complex
    np.testing.assert_array_equal(vals, [-2.0, 1.0, 0.5])
    assert stored_complex(to_jsonable(vals)).tolist() == vals.tolist()


def test_stored_only_refuses_to_compute_a_missing_result(tmp_path, monkeypatch):
    monkeypatch.setenv("WALKERLAB_STORED_ONLY", "1")      # (the fixture above unset it)
    with pytest.raises(WalkerlabError, match="is not stored for the current code"):
        cached("demo", {"a": 1}, lambda: {"x": 1}, folder=tmp_path)
    monkeypatch.delenv("WALKERLAB_STORED_ONLY")
    assert cached("demo", {"a": 1}, lambda: {"x": 1}, folder=tmp_path)["x"] == 1
    monkeypatch.setenv("WALKERLAB_STORED_ONLY", "1")
    assert cached("demo", {"a": 1}, lambda: {"x": 2}, folder=tmp_path)["x"] == 1
