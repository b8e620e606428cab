"""The documents' result tables are what their result files give (study/doc_tables.py): a number changed
in docs/results without regenerating the tables, or a table edited by hand, fails here."""
import json

import pytest

from pyjsb_whirl.study import doc_tables


def test_every_block_is_what_its_sources_give():
    assert doc_tables.stale() == [], "run: python -m pyjsb_whirl.study.doc_tables --write"


def test_every_source_exists_and_is_named_with_its_command():
    used = {name for _, _, name, _ in doc_tables.ROWS} | {"reproduce_summary.json"}
    assert used <= set(doc_tables.SOURCES)
    for name in doc_tables.SOURCES:
        json.loads((doc_tables.RESULTS / name).read_text())


def test_a_changed_result_makes_the_table_stale(tmp_path):
    """Copy the repository's documents and results, change one speed, and the check must see it."""
    import shutil
    for rel in ("README.md", "docs/control.md"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(doc_tables.REPO / rel, tmp_path / rel)
    shutil.copytree(doc_tables.RESULTS, tmp_path / "docs" / "results")
    assert doc_tables.stale(tmp_path) == []
    q = json.loads((tmp_path / "docs/results/q_on.json").read_text())
    q["qualified_critical_speed_mps"] += 0.5
    (tmp_path / "docs/results/q_on.json").write_text(json.dumps(q))
    assert doc_tables.stale(tmp_path) == ["README.md"]
    assert doc_tables.write(tmp_path) == ["README.md"]
    assert doc_tables.stale(tmp_path) == []
    assert f"**{q['qualified_critical_speed_mps']:.2f}," in (tmp_path / "README.md").read_text()


def test_missing_markers_are_an_error():
    with pytest.raises(ValueError, match="markers"):
        doc_tables.render("no markers here", "table", "x")
