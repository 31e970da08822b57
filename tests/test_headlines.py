"""The headline findings of README.md and REPRODUCTION.md quote only their committed tables
(issue 26): every number of ``docs/headlines.toml`` is read from its table and the sentence it
fills must stand in its document, naming the table."""

from __future__ import annotations

from pathlib import Path

import pytest

from wbj.experiments import headlines


def test_every_headline_number_is_its_tables():
    quotes = headlines.load_quotes()
    assert {q.doc for q in quotes} == {"README.md", "REPRODUCTION.md"}
    failures = headlines.check(quotes)
    assert not failures, "\n".join(f"{f.quote.doc}: {f.reason}" for f in failures)


def _tiny(tmp_path: Path, text: str, value: float = 1.25) -> list[headlines.Quote]:
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "t.csv").write_text(f"claim_id,margin\na,{value}\nb,2.0\n")
    (tmp_path / "DOC.md").write_text(text)
    spec = tmp_path / "h.toml"
    spec.write_text(
        '[[quote]]\ndoc = "DOC.md"\nsentence = "a margin of {0} mm (`results/t.csv`)"\n'
        '[[quote.value]]\ntable = "results/t.csv"\nwhere = { claim_id = "a" }\n'
        'column = "margin"\nformat = "+.2f"\n'
    )
    return headlines.load_quotes(spec)


def test_a_moved_number_fails_until_its_sentence_is_updated(tmp_path):
    quotes = _tiny(tmp_path, "We found\n  a margin of +1.25 mm (`results/t.csv`).")
    assert headlines.check(quotes, tmp_path) == []
    (tmp_path / "results" / "t.csv").write_text("claim_id,margin\na,1.5\nb,2.0\n")
    (failure,) = headlines.check(quotes, tmp_path)
    assert "a margin of +1.50 mm" in failure.reason


def test_a_sentence_must_name_its_table_and_select_one_row(tmp_path):
    quotes = _tiny(tmp_path, "a margin of +1.25 mm (`results/t.csv`)")
    unnamed = [q._replace(sentence="a margin of {0} mm") for q in quotes]
    (tmp_path / "DOC.md").write_text("a margin of +1.25 mm")
    assert "names none of its tables" in headlines.check(unnamed, tmp_path)[0].reason
    many = [q._replace(values=(q.values[0]._replace(where={}),)) for q in quotes]
    assert "selects 2 rows" in headlines.check(many, tmp_path)[0].reason
    total = [q._replace(values=(q.values[0]._replace(where={}, agg="sum"),)) for q in quotes]
    (tmp_path / "DOC.md").write_text("a margin of +3.25 mm (`results/t.csv`)")
    assert headlines.check(total, tmp_path) == []


def test_a_malformed_spec_is_refused(tmp_path):
    spec = tmp_path / "h.toml"
    spec.write_text('[[quote]]\ndoc = "README.md"\n')
    with pytest.raises(ValueError, match="lacks 'sentence'"):
        headlines.load_quotes(spec)
    spec.write_text('[[quote]]\ndoc = "R"\nsentence = "{0}"\n[[quote.value]]\ntable = "t"\n'
                    'column = "c"\nagg = "mode"\n')  # fmt: skip
    with pytest.raises(ValueError, match="unknown agg"):
        headlines.load_quotes(spec)
