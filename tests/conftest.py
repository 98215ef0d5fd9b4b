"""Test-wide setup: every test runs headless (no window, no display needed), and compiled
bytecode is kept between the suite's many Python processes."""

import os
import sys

import pytest

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

# The suite starts many Python processes: the xdist workers, and the children that tests kill
# or run as a command. With PYTHONDONTWRITEBYTECODE set (some machines set it for every
# shell), each of them compiles every module, and pytest rewrites every test file, from source
# again: about 7 s of CPU per worker before the first test. The suite writes bytecode into the
# gitignored __pycache__ folders instead, for itself and for its children.
sys.dont_write_bytecode = False
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)

STUDY_FIXTURES = frozenset(
    {"q_run", "neat_run", "straight4", "two_seed_batch", "q_straight", "envs_of_every_map"}
)
"""Fixtures that train a study run (or build every bundled map's tables): a few seconds each,
once per worker. A test that uses one, directly or through another fixture, is slow."""


@pytest.hookimpl(tryfirst=True)  # before -m "not slow" deselects by marker
def pytest_collection_modifyitems(items):
    for item in items:
        if STUDY_FIXTURES.intersection(item.fixturenames):
            item.add_marker(pytest.mark.slow)
