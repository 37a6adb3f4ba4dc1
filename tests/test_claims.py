"""Claim records: status computed from checks, strict ids, atomic records, scorecard."""

import json

import numpy as np
import pytest

from walkerbook.claims import ClaimError, ClaimRecorder, STATUSES, catalogue, load_records, scorecard

NB = "01-2d-3d-transitions"


def record_all(rec, **checks_by_id):
    for c in catalogue(rec.notebook):
        if c["id"] in checks_by_id:
            rec.check(c["id"], ours="x", checks=checks_by_id[c["id"]])
        else:
            rec.not_attempted(c["id"], reason="not in this test")


def test_catalogue_ids_are_unique_and_complete():
    ids = [c["id"] for c in catalogue()]
    assert len(ids) == len(set(ids)) == 34
    notebooks = {c["notebook"] for c in catalogue()}
    assert notebooks == {"01-2d-3d-transitions", "02-normal-forms", "03-quasiperiodic-grazing",
                         "04-discontinuity-control", "05-gait-control",
                         "06-musculoskeletal-model", "methods", "walkers"}


@pytest.mark.parametrize("checks, status", [
    ({"a": True, "b": np.bool_(True)}, "reproduced"),
    ({"a": True, "b": False}, "partial"),
    ({"a": False}, "not reproduced"),
    ({}, "not reproduced"),
])
def test_status_is_computed_from_checks(tmp_path, checks, status):
    rec = ClaimRecorder(NB, tmp_path)
    claim = rec.check("P1.period", ours="1.46 s", checks=checks, evidence="probe")
    assert claim.status == status
    for name, ok in checks.items():
        assert f"{'PASS' if ok else 'FAIL'}: {name}" in claim.evidence


def test_check_values_must_be_booleans(tmp_path):
    rec = ClaimRecorder(NB, tmp_path)
    with pytest.raises(ClaimError, match="single boolean"):
        rec.check("P1.period", ours="x", checks={"array": np.array([True, False])})
    with pytest.raises(ClaimError, match="single boolean"):
        rec.check("P1.period", ours="x", checks={"number": 1.0})


def test_unknown_foreign_and_duplicate_ids_raise(tmp_path):
    with pytest.raises(ClaimError, match="no claims are catalogued"):
        ClaimRecorder("no-such-notebook", tmp_path)
    rec = ClaimRecorder(NB, tmp_path)
    with pytest.raises(ClaimError, match="not one of"):
        rec.check("P2.example", ours="x", checks={"a": True})
    rec.not_attempted("P1.cost", reason="later")
    with pytest.raises(ClaimError, match="already recorded"):
        rec.not_attempted("P1.cost", reason="again")


def test_write_requires_every_claim_and_round_trips(tmp_path):
    rec = ClaimRecorder(NB, tmp_path)
    rec.check("P1.period", ours="1.46 s", checks={"within 10 %": True})
    with pytest.raises(ClaimError, match="did not record"):
        rec.write()
    record_all(ClaimRecorder(NB, tmp_path), **{"P1.period": {"ok": True}})
    rec2 = ClaimRecorder(NB, tmp_path)
    record_all(rec2, **{"P1.period": {"ok": True}, "P1.cost": {"ok": False, "ok2": True}})
    path = rec2.write()
    data = json.loads(path.read_text())
    assert [d["id"] for d in data] == [c["id"] for c in catalogue(NB)]
    assert set(data[0]) >= {"id", "statement", "thesis", "ours", "status", "evidence"}
    assert not list(tmp_path.glob(".*.tmp"))          # no temporary file left behind
    records = load_records(tmp_path)
    assert records["P1.period"]["status"] == "reproduced"
    assert records["P1.cost"]["status"] == "partial"
    assert "| P1.period |" in rec2.table()


def test_scorecard_lists_every_claim_and_marks_missing_records(tmp_path):
    rec = ClaimRecorder(NB, tmp_path)
    record_all(rec, **{"P1.period": {"ok": True}})
    rec.write()
    rows = {r["id"]: r for r in scorecard(tmp_path)}
    assert len(rows) == len(catalogue())
    assert rows["P1.period"]["status"] == "reproduced"
    assert rows["P2.example"]["status"] == "not reproduced"
    assert "no record" in rows["P2.example"]["evidence"]
    assert all(r["status"] in STATUSES for r in rows.values())


def test_corrupt_or_invalid_records_raise(tmp_path):
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(ClaimError, match="not valid JSON"):
        load_records(tmp_path)
    (tmp_path / "bad.json").write_text(json.dumps([{"id": "P1.cost", "status": "done"}]))
    with pytest.raises(ClaimError, match="has status"):
        load_records(tmp_path)


def test_a_verdict_reports_every_criterion_and_records_its_status(tmp_path):
    from walkerbook.claims import Criterion, Verdict
    v = Verdict("P1.period", "1.42 s", (Criterion("within 10 % of 1.5 s", True, "1.42 s"),
                                        Criterion("limping within 10 %", False, "1.80 s")))
    assert v.status == "partial" and v.checks == {"within 10 % of 1.5 s": True,
                                                  "limping within 10 %": False}
    text = v.report()
    assert "PASS  within 10 % of 1.5 s  [1.42 s]" in text and "FAIL  limping" in text
    rec = ClaimRecorder(NB, tmp_path)
    assert rec.record(v).status == "partial"
    with pytest.raises(ClaimError, match="single boolean"):
        Criterion("x", 1.0)
