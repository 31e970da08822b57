"""The study store keeps its promises: every record carries a checksum; a record that cannot be
trusted (truncated, not JSON, a field missing, edited by hand) is moved to ``quarantine/`` with
a warning naming it, and its run is computed again; the committed stores (no checksum: legacy
records) are read as they are; two studies on one store keep a table each.

The runs are of a fake kind (this module's :func:`fake_run`: a row computed from the inputs,
no simulation) on a LocalCluster of one worker on 127.0.0.1."""

from __future__ import annotations

import json
import re
import shutil
import warnings
from pathlib import Path

import pytest

from wbj.experiments.study import Run, Store, Study, run_study
from wbj.experiments.study import keys as keys_module
from wbj.experiments.study.kinds import KINDS, Kind, Outcome, register_kind
from wbj.experiments.study.runner import study_keys
from wbj.experiments.study.store import (
    CHECKSUM,
    CorruptRecordWarning,
    Record,
    encode_record,
    record_checksum,
)

REPO = Path(__file__).resolve().parents[1]
FAKE = "fake-store"


def fake_run(run: Run) -> Outcome:
    """The fake kind: a value that tells the run's inputs apart (seed and K_com)."""
    return Outcome({"value_m": expected_value(run)})


def expected_value(run: Run) -> float:
    return 10.0 * run.seed + run.controller_gains().K_com


@pytest.fixture(scope="module")
def cluster():
    """One worker: the runs take microseconds."""
    from wbj.experiments.study import cluster as runner_cluster

    with runner_cluster(None, 1) as client:
        yield client.cluster


@pytest.fixture
def fake_kind(monkeypatch):
    monkeypatch.setitem(KINDS, FAKE, KINDS["case"])  # restored after the test
    register_kind(Kind(FAKE, run=f"{__name__}:fake_run"))


@pytest.fixture
def frozen_code(monkeypatch):
    """The code digest taken once for the test (the tree is shared with engineers editing it)."""
    digest = keys_module.code_digest
    fixed: dict = {}

    def once(targets=()):
        return fixed.setdefault(tuple(targets), digest(targets))

    monkeypatch.setattr(keys_module, "code_digest", once)


def fake_study(n: int = 3, name: str = "fake", k_com: float = 2.0) -> Study:
    runs = [Run(kind=FAKE, target=1, controller="hybrid", seed=s, gains={"K_com": k_com})
            for s in range(n)]  # fmt: skip
    return Study(tuple(runs), name=name)


def _run(study: Study, store: Path, cluster):
    return run_study(study, store, scheduler=cluster.scheduler_address, progress=False)


def _record(key: str = "k" * 32, value: float = 1.5) -> Record:
    return Record(key, {"value_m": value, "fell": False}, None, 0.25, {"kind": FAKE, "seed": 0})


# ---------------------------------------------------------------------------- records, no cluster
def test_a_record_is_written_with_the_checksum_of_its_content_and_reads_back(tmp_path):
    store, record = Store(tmp_path), _record()
    store.put(record)
    data = json.loads((store.records / f"{record.key}.json").read_text())
    stated = data.pop(CHECKSUM)
    assert len(stated) == 64 and stated == record_checksum(data)
    assert store.get(record.key) == record
    nan = record._replace(seconds=float("nan"), error="TimeoutError: passed")
    assert encode_record(nan) == encode_record(nan)  # canonical: NaN included


def _truncate(text: str) -> str:
    return text[: len(text) // 2]


def _hand_edit(text: str) -> str:
    return text.replace('"value_m": 1.5', '"value_m": 2.5')


def _drop_row(text: str) -> str:
    data = json.loads(text)
    del data["row"]
    return json.dumps(data)


def _wrong_type(text: str) -> str:
    data = json.loads(text)
    data.pop(CHECKSUM)
    data["seconds"] = "fast"
    return json.dumps(data)


def _other_key(text: str) -> str:
    data = json.loads(text)
    data["key"] = "x" * 32
    data[CHECKSUM] = record_checksum({k: v for k, v in data.items() if k != CHECKSUM})
    return json.dumps(data)


@pytest.mark.parametrize(
    ("damage", "reason"),
    [(_truncate, "not JSON"), (lambda t: "", "not JSON"), (lambda t: "[1, 2]", "not a JSON object"),
     (_hand_edit, "checksum does not match"), (_drop_row, "missing field(s) ['row']"),
     (_wrong_type, "['seconds'] of the wrong type"), (_other_key, "holds key 'xxxx")],
)  # fmt: skip
def test_a_record_that_cannot_be_trusted_is_moved_aside_with_a_warning_naming_it(
    tmp_path, damage, reason
):
    store, record = Store(tmp_path), _record()
    store.put(record)
    path = store.records / f"{record.key}.json"
    damaged = damage(path.read_text())
    path.write_text(damaged)
    with pytest.warns(CorruptRecordWarning) as caught:
        assert store.get(record.key) is None
    message = str(caught[0].message)
    assert str(path) in message and reason in message and "computed again" in message
    assert not path.exists()
    assert (store.quarantine / path.name).read_text() == damaged  # kept, for a look
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert store.get(record.key) is None and not store.done(record.key)  # missing, quietly


def test_bytes_that_are_not_text_and_a_second_quarantine_of_one_key(tmp_path):
    store, record = Store(tmp_path), _record()
    path = store.records / f"{record.key}.json"
    for content in (b"\xff\xfe\x00garbage", b'{"key": '):
        store.records.mkdir(parents=True, exist_ok=True)
        path.write_bytes(content)
        with pytest.warns(CorruptRecordWarning, match="cannot be read|not JSON"):
            assert store.get(record.key) is None
    kept = sorted(p.name for p in store.quarantine.iterdir())
    assert kept == [f"{record.key}.1.json", f"{record.key}.json"]  # the first not overwritten


def test_a_legacy_record_without_checksum_is_read_as_it_is(tmp_path):
    store, record = Store(tmp_path), _record()
    store.records.mkdir(parents=True)
    text = json.dumps(record._asdict(), indent=1, sort_keys=True)  # as written before checksums
    (store.records / f"{record.key}.json").write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert store.get(record.key) == record
    assert not store.quarantine.exists()


def _committed_stores() -> list[Path]:
    return sorted(p.parent for p in (REPO / "results").glob("**/records") if p.is_dir())


def test_every_committed_store_is_read_without_quarantine(tmp_path):
    """The stores under results/ (records without checksum) read whole: no record set aside,
    none missing; their tables read too. (Read on a copy: the test writes nothing there.)"""
    stores = _committed_stores()
    assert any(p.name == "ensemble" for p in stores)
    for i, source in enumerate(stores):  # several stores share a name (ensemble, per engine)
        copy = Store(shutil.copytree(source, tmp_path / f"{i}-{source.name}"))
        names = sorted(p.stem for p in copy.records.glob("*.json"))
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            records = [copy.get(key) for key in names]
        assert all(r is not None and r.key == k for r, k in zip(records, names, strict=True))
        assert not copy.quarantine.exists()
        if copy.parquet.exists():
            assert len(copy.table()) == len(names)


def test_an_unreadable_table_or_owner_file_is_an_error_naming_it(tmp_path):
    store = Store(tmp_path)
    with pytest.raises(ValueError, match=r"runs\.parquet: no such table"):
        store.table()
    store.parquet.write_bytes(b"PAR1 not really")
    with pytest.raises(ValueError, match=r"runs\.parquet: not a readable parquet table"):
        store.table()
    (tmp_path / "study.json").write_text('{"name": ')
    with pytest.raises(ValueError, match=r"study\.json: cannot be read"):
        store.table_path("any")


# ---------------------------------------------------------------------------- on the runner
def test_a_truncated_record_is_computed_again_by_the_next_study(cluster, tmp_path, fake_kind,
                                                                frozen_code):  # fmt: skip
    study = fake_study()
    first = _run(study, tmp_path, cluster)
    assert (first.computed, first.failed) == (3, 0)
    store, keys = Store(tmp_path), study_keys(study)
    victim = store.records / f"{keys[1]}.json"
    victim.write_text(_truncate(victim.read_text()))
    with pytest.warns(CorruptRecordWarning, match=re.escape(str(victim))):
        again = _run(study, tmp_path, cluster)
    assert (again.computed, again.cached, again.failed) == (1, 2, 0)
    assert (store.quarantine / victim.name).exists()
    assert list(again.frame.value_m) == [expected_value(r) for r in study.runs]
    assert store.get(keys[1]) is not None  # written again, whole and checked


def test_a_hand_edited_record_is_set_aside_and_its_true_value_computed(
    cluster, tmp_path, fake_kind, frozen_code
):
    study = fake_study()
    _run(study, tmp_path, cluster)
    store, key = Store(tmp_path), study_keys(study)[2]
    path = store.records / f"{key}.json"
    true = expected_value(study.runs[2])
    path.write_text(path.read_text().replace(f'"value_m": {true}', '"value_m": -1.0'))
    with pytest.warns(CorruptRecordWarning, match="checksum does not match"):
        again = _run(study, tmp_path, cluster)
    assert (again.computed, again.cached) == (1, 2)
    assert again.frame.value_m[2] == true and store.table().value_m[2] == true


def test_two_studies_on_one_store_keep_a_table_each(cluster, tmp_path, fake_kind, frozen_code):
    """The store's first study owns runs.parquet; a second (other runs, one shared) writes
    tables/<name>.parquet and leaves it; the shared run is computed once."""
    first = fake_study(2, name="first")
    second = fake_study(3, name="second study")  # runs 0 and 1 are the first study's
    a = _run(first, tmp_path, cluster)
    b = _run(second, tmp_path, cluster)
    assert (b.computed, b.cached) == (1, 2)
    store = Store(tmp_path)
    assert store.owner() == "first" and store.table().equals(a.frame)
    path = store.table_path("second study")
    assert path.parent == tmp_path / "tables" and path.name.startswith("second_study-")
    assert store.table("second study").equals(b.frame) and len(b.frame) == 3
    third = fake_study(2, name="first", k_com=3.0)  # the owner again, edited: its table again
    c = _run(third, tmp_path, cluster)
    assert store.table().equals(c.frame) and list(c.frame.value_m) == [3.0, 13.0]
    assert store.table("second study").equals(b.frame)


def test_a_store_of_before_owners_is_adopted_by_the_next_study(cluster, tmp_path, fake_kind,
                                                               frozen_code):  # fmt: skip
    study = fake_study(2, name="old")
    _run(study, tmp_path, cluster)
    (tmp_path / "study.json").unlink()  # as the committed stores are
    again = _run(study, tmp_path, cluster)
    assert again.cached == 2 and Store(tmp_path).owner() == "old"
    assert Store(tmp_path).table().equals(again.frame)


def test_verify_counts_the_records_and_adds_checksums_to_legacy_ones(tmp_path, capsys):
    """``python -m wbj.experiments.study.store DIR``: a committed (legacy) store is counted as
    such; ``--add-checksums`` gives every record its checksum with the content unchanged."""
    from wbj.experiments.study.store import main

    source = REPO / "results" / "ensemble"
    copy = Store(shutil.copytree(source, tmp_path / "ensemble"))
    n = len(list(copy.records.glob("*.json")))
    before = {p.stem: copy.get(p.stem) for p in copy.records.glob("*.json")}
    assert main([str(copy.root)]) == 0
    assert capsys.readouterr().out == f"{copy.root}: checked=0 legacy={n} set_aside=0 added=0\n"
    assert main([str(copy.root), "--add-checksums"]) == 0
    assert f"added={n}" in capsys.readouterr().out
    assert copy.verify() == (n, 0, 0, 0)
    assert {key: copy.get(key) for key in before} == before
    victim = sorted(copy.records.glob("*.json"))[0]
    victim.write_text(victim.read_text().replace('"error": null', '"error": "edited"'))
    with pytest.warns(CorruptRecordWarning, match=re.escape(str(victim))):
        assert copy.verify() == (n - 1, 0, 1, 0)
    assert main([str(tmp_path / "nowhere")]) == 2
    assert "is not a store" in capsys.readouterr().err
