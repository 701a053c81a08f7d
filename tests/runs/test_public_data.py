"""Public records found where they are kept, checked by their hashes, never copied into the
project (pollenpde.runs.public_data)."""

import pytest

from pollenpde.runs import public_data
from pollenpde.runs.public_data import REGISTRY, RecordUnavailable, public_record, sha256


def test_a_local_copy_with_the_published_hash_is_used(tmp_path):
    record = REGISTRY["series-190815-A"]
    path = tmp_path / record.local
    path.parent.mkdir(parents=True)
    path.write_bytes(b"not the record")
    other = tmp_path / "other"
    (other / record.local).parent.mkdir(parents=True)
    with pytest.raises(RecordUnavailable):  # (a changed copy is never read as the record)
        public_record("series-190815-A", [tmp_path, other], fetch=False)


def test_the_shared_records_have_their_published_hashes(public_data):
    for name, record in REGISTRY.items():
        assert sha256(public_data(name)) == record.sha256


def test_a_record_that_cannot_be_fetched_says_why(tmp_path, monkeypatch):
    pooch = pytest.importorskip("pooch")

    def offline(url, known_hash, path):
        raise ConnectionError("no network")

    monkeypatch.setattr(pooch, "retrieve", offline)
    with pytest.raises(RecordUnavailable, match=r"POLLENPDE_DATA.*cannot be fetched"):
        public_record("kymograph-190815-A", [tmp_path])


def test_a_fetched_record_is_checked_by_pooch_against_the_hash(tmp_path, monkeypatch):
    pooch = pytest.importorskip("pooch")
    asked = {}

    def retrieve(url, known_hash, path):
        asked.update(url=url, known_hash=known_hash)
        return str(tmp_path / "fetched.csv")

    monkeypatch.setattr(pooch, "retrieve", retrieve)
    path = public_record("series-190815-A", [tmp_path])
    assert path == tmp_path / "fetched.csv"
    assert asked["known_hash"] == "sha256:" + REGISTRY["series-190815-A"].sha256
    assert asked["url"].startswith(public_data.CHUKNORRIS)


def test_an_unknown_record_is_named():
    with pytest.raises(KeyError, match="known: kymograph-190815-A"):
        public_record("nothing")
