"""Claim records: what each notebook reproduces, with a status computed from its checks.

Every claim of the book has an id (for example ``P1.period``) in the claim catalogue shipped
with the package (:func:`catalogue`). A notebook makes a :class:`ClaimRecorder`, records each
of its claims with :meth:`ClaimRecorder.check` (the status follows from the boolean checks
the notebook computed; it is never typed in) or :meth:`ClaimRecorder.not_attempted`, and
ends with :meth:`ClaimRecorder.write`, which stores
``$WALKERLAB_RESULTS/<notebook>.json`` as a list of objects
``{"id", "statement", "thesis", "ours", "status", "evidence"}``.

The book's scorecard page reads every record with :func:`scorecard`.

Examples
--------
>>> rec = ClaimRecorder("01-2d-3d-transitions")            # doctest: +SKIP
>>> rec.check("P1.period", ours="1.46 s",
...           checks={"within 10 % of 1.5 s": abs(1.46 - 1.5) < 0.15},
...           evidence="Newton shooting on the touchdown section")   # doctest: +SKIP
>>> rec.write()                                            # doctest: +SKIP
"""

from __future__ import annotations

import json
import os
from dataclasses import asdict, dataclass
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Mapping

import numpy as np

from walkerlab.errors import WalkerlabError
from walkerlab.io import write_json_atomic

from .paths import results_dir

__all__ = [
    "STATUSES",
    "Claim",
    "ClaimError",
    "Criterion",
    "Verdict",
    "ClaimRecorder",
    "catalogue",
    "load_records",
    "scorecard",
]

class ClaimError(WalkerlabError, ValueError):
    """A claim record is malformed: unknown id, wrong notebook, duplicate, or missing claims."""


#: The three statuses a claim can have, best first.
STATUSES = ("reproduced", "partial", "not reproduced")


@lru_cache(maxsize=1)
def _catalogue() -> tuple[dict, ...]:
    text = resources.files(__package__).joinpath("claims_catalogue.json").read_text("utf-8")
    return tuple(json.loads(text)["claims"])


def catalogue(notebook: str | None = None) -> list[dict]:
    """Return the claim catalogue, optionally only the claims of one notebook.

    Parameters
    ----------
    notebook : str, optional
        Notebook stem, e.g. ``"01-2d-3d-transitions"``.

    Returns
    -------
    list of dict
        Entries with keys ``id``, ``notebook``, ``statement``, ``thesis``.
    """
    entries = [dict(c) for c in _catalogue()]
    if notebook is None:
        return entries
    return [c for c in entries if c["notebook"] == notebook]


def _status_from_checks(checks: Mapping[str, bool]) -> str:
    if not checks:
        return "not reproduced"
    passed = sum(checks.values())
    if passed == len(checks):
        return "reproduced"
    return "partial" if passed else "not reproduced"


@dataclass(frozen=True)
class Claim:
    """One recorded claim.

    Attributes
    ----------
    id, statement, thesis : str
        From the catalogue.
    ours : str
        What this book computed, as text with units.
    status : str
        One of :data:`STATUSES`, computed from ``checks``.
    evidence : str
        How it was computed and which checks passed or failed.
    checks : dict
        Name of each check and whether it passed.
    """

    id: str
    statement: str
    thesis: str
    ours: str
    status: str
    evidence: str
    checks: dict

    def as_record(self) -> dict:
        """Return the JSON record (the catalogue format plus the individual checks)."""
        return asdict(self)


@dataclass(frozen=True)
class Criterion:
    """One test a claim is judged by: what it asks, the measured value it judged, and
    whether it passed.

    Attributes
    ----------
    name : str
        The test, as a sentence (with its threshold), e.g. ``"symmetric within 10 % of
        1.5 s"``.
    passed : bool
    value : str
        The measured value(s) it judged, as text with units (what a reader checks).
    """

    name: str
    passed: bool
    value: str = ""

    def __post_init__(self):
        if not isinstance(self.passed, (bool, np.bool_)):
            raise ClaimError(f"criterion {self.name!r} must pass or fail with a single "
                             f"boolean, got {type(self.passed).__name__}")
        object.__setattr__(self, "passed", bool(self.passed))


@dataclass(frozen=True)
class Verdict:
    """A claim judged by a chapter's verdict function: the claim, our values, and every
    criterion with its value and outcome (the status follows from them, as in
    :meth:`ClaimRecorder.check`).

    Attributes
    ----------
    claim : str
        Catalogue id, e.g. ``"P1.period"``.
    ours : str
        Our value(s), as text with units.
    criteria : tuple of Criterion
    evidence : str
        Where the evidence is (figure, study).
    """

    claim: str
    ours: str
    criteria: tuple
    evidence: str = ""

    @property
    def checks(self) -> dict:
        """Criterion name -> passed."""
        return {c.name: c.passed for c in self.criteria}

    @property
    def status(self) -> str:
        """``reproduced``, ``partial`` or ``not reproduced`` (see :meth:`ClaimRecorder.check`)."""
        return _status_from_checks(self.checks)

    def report(self) -> str:
        """The claim, its status and one line per criterion (PASS/FAIL, test, value)."""
        lines = [f"{self.claim}: {self.status} ({self.ours})"]
        for c in self.criteria:
            lines.append(f"  {'PASS' if c.passed else 'FAIL'}  {c.name}"
                         + (f"  [{c.value}]" if c.value else ""))
        return "\n".join(lines)


class ClaimRecorder:
    """Collects the claims of one notebook and writes them as a JSON record.

    Parameters
    ----------
    notebook : str
        The notebook stem (file name without ``.ipynb``); it must own claims in the catalogue.
    directory : str or pathlib.Path, optional
        Where to write; default :func:`walkerbook.paths.results_dir`.

    Raises
    ------
    ClaimError
        If the catalogue has no claims for ``notebook``.
    """

    def __init__(self, notebook: str, directory: str | os.PathLike | None = None):
        self.notebook = notebook
        self.directory = Path(directory) if directory is not None else results_dir()
        self._expected = {c["id"]: c for c in catalogue(notebook)}
        if not self._expected:
            known = sorted({c["notebook"] for c in catalogue()})
            raise ClaimError(f"no claims are catalogued for notebook {notebook!r}; "
                             f"known notebooks: {', '.join(known)}")
        self._claims: dict[str, Claim] = {}

    def _entry(self, claim_id: str) -> dict:
        if claim_id not in self._expected:
            raise ClaimError(f"claim {claim_id!r} is not one of notebook {self.notebook!r}'s "
                             f"claims: {', '.join(self._expected)}")
        if claim_id in self._claims:
            raise ClaimError(f"claim {claim_id!r} was already recorded in this notebook")
        return self._expected[claim_id]

    def check(self, claim_id: str, *, ours: str, checks: Mapping[str, bool],
              evidence: str = "") -> Claim:
        """Record a claim whose status follows from ``checks``.

        Parameters
        ----------
        claim_id : str
            Catalogue id, e.g. ``"P1.period"``.
        ours : str
            Our value(s), as text with units.
        checks : mapping
            Name of each assertion the notebook made about the claim -> its outcome (bool). All pass:
            ``reproduced``; some pass: ``partial``; none pass (or no checks): ``not reproduced``.
        evidence : str, optional
            Where the evidence is (figure, method).

        Returns
        -------
        Claim
            The recorded claim.

        Raises
        ------
        ClaimError
            Unknown or duplicate id, or a check value that is not a boolean.
        """
        entry = self._entry(claim_id)
        clean = {}
        for name, value in checks.items():
            if not isinstance(value, (bool, np.bool_)):
                raise ClaimError(f"check {name!r} of {claim_id} must be a single boolean, "
                                 f"got {type(value).__name__}")
            clean[str(name)] = bool(value)
        status = _status_from_checks(clean)
        summary = "; ".join(f"{'PASS' if ok else 'FAIL'}: {n}" for n, ok in clean.items())
        full_evidence = " | ".join(s for s in (evidence, summary) if s)
        claim = Claim(claim_id, entry["statement"], entry["thesis"], ours, status,
                      full_evidence, clean)
        self._claims[claim_id] = claim
        return claim

    def record(self, verdict: Verdict) -> Claim:
        """Record a claim judged by a verdict function (:meth:`check` with its values).

        Raises
        ------
        ClaimError
            Unknown or duplicate id.
        """
        return self.check(verdict.claim, ours=verdict.ours, checks=verdict.checks,
                          evidence=verdict.evidence)

    def not_attempted(self, claim_id: str, reason: str) -> Claim:
        """Record a claim the notebook does not (yet) address: status ``not reproduced``.

        Parameters
        ----------
        claim_id : str
            Catalogue id.
        reason : str
            Why it is not addressed (e.g. which issue will do it).
        """
        entry = self._entry(claim_id)
        claim = Claim(claim_id, entry["statement"], entry["thesis"], "not computed",
                      "not reproduced", reason, {})
        self._claims[claim_id] = claim
        return claim

    @property
    def claims(self) -> list[Claim]:
        """The claims recorded so far, in catalogue order."""
        return [self._claims[i] for i in self._expected if i in self._claims]

    def write(self) -> Path:
        """Write ``<directory>/<notebook>.json`` atomically and return its path.

        Raises
        ------
        ClaimError
            If some of the notebook's catalogued claims were not recorded.
        """
        missing = [i for i in self._expected if i not in self._claims]
        if missing:
            raise ClaimError(f"notebook {self.notebook!r} did not record {', '.join(missing)}; "
                             "record each with check() or not_attempted()")
        target = self.directory / f"{self.notebook}.json"
        write_json_atomic(target, [c.as_record() for c in self.claims], indent=1)
        return target

    def table(self) -> str:
        """Return the recorded claims as a Markdown table (for display in a notebook)."""
        rows = ["| claim | thesis | ours | status |", "|---|---|---|---|"]
        rows += [f"| {c.id} | {c.thesis} | {c.ours} | **{c.status}** |" for c in self.claims]
        return "\n".join(rows)

    def _repr_markdown_(self) -> str:
        return self.table()


def load_records(directory: str | os.PathLike | None = None) -> dict[str, dict]:
    """Read every claim record in ``directory``.

    Parameters
    ----------
    directory : str or pathlib.Path, optional
        Default :func:`walkerbook.paths.results_dir`.

    Returns
    -------
    dict
        Claim id -> record.

    Raises
    ------
    ClaimError
        If a record file is not valid JSON, or a record has an unknown status.
    """
    folder = Path(directory) if directory is not None else results_dir()
    records: dict[str, dict] = {}
    for path in sorted(folder.glob("*.json")):
        try:
            entries = json.loads(path.read_text("utf-8"))
        except json.JSONDecodeError as exc:
            raise ClaimError(f"claim record {path} is not valid JSON ({exc}); delete it and "
                             "re-run its notebook") from exc
        for rec in entries:
            if rec.get("status") not in STATUSES:
                raise ClaimError(f"claim {rec.get('id')} in {path} has status "
                                 f"{rec.get('status')!r}, not one of {STATUSES}")
            records[rec["id"]] = rec
    return records


def scorecard(directory: str | os.PathLike | None = None) -> list[dict]:
    """Return one row per catalogued claim, merged with the records found.

    Claims without a record get status ``not reproduced`` and evidence ``no record``.

    Parameters
    ----------
    directory : str or pathlib.Path, optional
        Default :func:`walkerbook.paths.results_dir`.

    Returns
    -------
    list of dict
        Keys ``id``, ``notebook``, ``statement``, ``thesis``, ``ours``, ``status``, ``evidence``.
    """
    records = load_records(directory)
    rows = []
    for entry in catalogue():
        rec = records.get(entry["id"])
        row = dict(entry)
        if rec is None:
            row.update(ours="not computed", status="not reproduced",
                       evidence="no record (the notebook was not run)")
        else:
            row.update(ours=rec["ours"], status=rec["status"], evidence=rec["evidence"])
        rows.append(row)
    return rows
