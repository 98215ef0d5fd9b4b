"""Test-wide setup: every test runs headless (no window, no display needed), and compiled
bytecode is kept between the suite's many Python processes. Also the small synthetic tracks
(an oval drawn with pygame into a tmp folder) that the simulator's tests and the NEAT drive's
tests in tests/study drive on."""

import json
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


# -- small synthetic tracks ---------------------------------------------------------------------


def write_track(
    folder,
    name="oval",
    size=(480, 320),
    outer=(20, 20, 440, 280),
    inner=None,
    start=(240, 230, 0),
    checkpoints=None,
    finish=None,
):
    """A stadium-like ring: grass, a white wall band, an asphalt ring with a white island."""
    import pygame

    w, h = size
    surf = pygame.Surface(size)
    surf.fill((255, 255, 255))
    x, y, ow, oh = outer
    pygame.draw.rect(
        surf, (90, 90, 90), pygame.Rect(x + 20, y + 20, ow - 40, oh - 40), border_radius=70
    )
    inner = inner or (140, 140, 200, 40)
    pygame.draw.rect(surf, (255, 255, 255), pygame.Rect(*inner), border_radius=20)
    image = folder / f"{name}.png"
    pygame.image.save(surf, str(image))
    checkpoints = checkpoints or [
        {"x": 390, "y": 160, "radius": 50},
        {"x": 240, "y": 90, "radius": 50},
        {"x": 90, "y": 160, "radius": 50},
    ]
    data = {
        "name": name,
        "image": image.name,
        "start": {"x": start[0], "y": start[1], "angle": start[2]},
        "checkpoints": checkpoints,
        "finish_line": finish or [[200, 180], [200, 280]],
        "wall_color": [255, 255, 255],
        "aspects": {
            "total_distance": 1000,
            "straight_sections": 4,
            "turn_sections": 4,
            "turn_sharpness": 90,
            "track_width": 80,
        },
    }
    path = folder / f"{name}.json"
    path.write_text(json.dumps(data))
    return path


@pytest.fixture
def oval_path(tmp_path):
    return write_track(tmp_path)


@pytest.fixture
def oval(oval_path):
    import sim

    return sim.load_track(oval_path)


@pytest.fixture
def track_writer():
    """``write_track`` itself, for tests that draw variants of the oval."""
    return write_track
