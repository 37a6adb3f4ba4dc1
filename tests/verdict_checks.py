"""Assertions shared by the chapter-verdict tests (tests/test_chapter_*.py).

``today`` maps a claim id to ``(status, {criterion name: passed})``: what the chapter
recorded before its verdicts moved out of the notebook.
"""


def assert_today(verdict, today):
    """The verdict has today's criteria, outcomes and status, and every criterion a value."""
    status, checks = today[verdict.claim]
    assert verdict.checks == checks
    assert verdict.status == status
    assert all(c.value for c in verdict.criteria)


def assert_breaks(verdict, name, today):
    """Criterion ``name`` fails, every other one is as today, and the status changed."""
    status, checks = today[verdict.claim]
    assert verdict.checks == dict(checks, **{name: False})
    assert verdict.status != status
