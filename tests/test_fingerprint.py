"""The recorded fingerprint of 120 cases (240 plans, tests/fingerprint.py) still holds, bit for
bit: a restructuring changes no result. A change meant to change results re-records it with
``python tests/fingerprint.py --write`` and says which cases moved and why."""

import json

import pytest

from fingerprint import CASES, PATH, fingerprint

STORED = json.loads(PATH.read_text())


def test_every_case_is_recorded():
    assert sorted(STORED, key=int) == [str(s) for s in range(CASES)]


@pytest.mark.parametrize("seed", range(CASES))
def test_case_matches(seed):
    assert fingerprint(seed) == STORED[str(seed)]
