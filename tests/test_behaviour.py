"""Every command line of the record still does what it did: the same exit code, the same files and
result keys, and the same actuation to 1e-10 relative (the record is ``tests/data/behaviour.*``)."""

import json

import numpy as np
import pytest

from behaviour import DATA, cases, run

RECORD = json.loads((DATA / "behaviour.json").read_text())
CASES = cases()


def test_the_record_covers_every_case():
    assert set(RECORD) == set(CASES)


@pytest.mark.parametrize("name", sorted(CASES))
def test_behaviour_is_unchanged(name):
    rec, u = run(name, CASES[name])
    want = RECORD[name]
    assert rec["exit"] == want["exit"]
    assert rec["files"] == want["files"]
    assert rec.get("result_keys") == want.get("result_keys")
    assert rec.get("u_names") == want.get("u_names")
    with np.load(DATA / "behaviour.npz") as ref:
        if name not in ref.files:
            assert u is None
            return
        expected = ref[name]
    assert u is not None and u.shape == expected.shape
    scale = np.abs(expected).max()
    assert np.abs(u - expected).max() <= 1e-10 * scale
