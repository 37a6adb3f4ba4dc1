"""Sphinx extension of the walkerlab book: the reproduction scorecard.

``{walkerlab-scorecard}`` renders one table of every catalogued claim with the status its
notebook computed (read from ``$WALKERLAB_RESULTS`` by :func:`walkerbook.claims.scorecard`).
The scorecard page is read after every other page, so that records written by notebooks
executed in the same build are seen, and it is re-read on every build.
"""

from __future__ import annotations

from collections import Counter

from docutils import nodes
from docutils.parsers.rst import Directive

from walkerbook.claims import STATUSES, scorecard

SCORECARD_DOC = "scorecard"
COLUMNS = (("claim", "id", 10), ("thesis", "thesis", 22), ("ours", "ours", 22),
           ("status", "status", 10), ("evidence", "evidence", 36))


def _cell(text: str, classes=()) -> nodes.entry:
    entry = nodes.entry()
    entry += nodes.paragraph(text=text, classes=list(classes))
    return entry


class ScorecardDirective(Directive):
    has_content = False

    def run(self):
        rows = scorecard()
        counts = Counter(r["status"] for r in rows)
        summary = nodes.paragraph(text=", ".join(f"{counts.get(s, 0)} {s}" for s in STATUSES)
                                  + f" (of {len(rows)} claims).")
        table = nodes.table(classes=["walkerlab-scorecard"])
        group = nodes.tgroup(cols=len(COLUMNS))
        table += group
        for _, _, width in COLUMNS:
            group += nodes.colspec(colwidth=width)
        head = nodes.thead()
        header = nodes.row()
        for title, _, _ in COLUMNS:
            header += _cell(title)
        head += header
        group += head
        body = nodes.tbody()
        for r in rows:
            row = nodes.row(classes=["status-" + r["status"].replace(" ", "-")])
            for _, key, _ in COLUMNS:
                row += _cell(r[key], classes=["claim-status"] if key == "status" else ())
            body += row
        group += body
        return [summary, table]


def _read_scorecard_last(app, env, docnames):
    if SCORECARD_DOC in docnames:
        docnames.remove(SCORECARD_DOC)
        docnames.append(SCORECARD_DOC)


def _always_reread_scorecard(app, env, added, changed, removed):
    return [SCORECARD_DOC] if SCORECARD_DOC in env.found_docs else []


def setup(app):
    app.add_directive("walkerlab-scorecard", ScorecardDirective)
    app.connect("env-get-outdated", _always_reread_scorecard)
    app.connect("env-before-read-docs", _read_scorecard_last)
    return {"version": "0.1", "parallel_read_safe": False, "parallel_write_safe": True}
