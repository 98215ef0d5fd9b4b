"""Small synthetic tracks for simulator tests, drawn with pygame into tmp folders."""

import json

import pygame
import pytest

import sim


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
    return sim.load_track(oval_path)


@pytest.fixture
def track_writer():
    """``write_track`` itself, for tests that draw variants of the oval."""
    return write_track
