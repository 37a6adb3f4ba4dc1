"""Every chapter's cached studies: each one's result is stored for the current code and data,
and data/cache holds nothing that no current study reads."""

import pytest

from walkerlab.studies import MODULES, stale_results, stored_paths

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
