"""The suite's own bookkeeping: ``tests/conftest.py`` marks slow every test that uses one of
``STUDY_FIXTURES``; a fixture renamed or removed there would silently make its tests quick."""

import re
from pathlib import Path

from tests.conftest import STUDY_FIXTURES

TESTS = Path(__file__).resolve().parent


def test_every_study_fixture_named_in_conftest_is_a_fixture_of_the_suite():
    defined = set()
    for path in TESTS.rglob("*.py"):
        text = path.read_text(encoding="utf-8")
        defined |= set(re.findall(r"@pytest\.fixture[^\n]*\ndef (\w+)\(", text))
    assert sorted(STUDY_FIXTURES - defined) == []
