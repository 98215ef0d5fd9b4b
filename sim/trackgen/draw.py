"""Rasterise a generated track with pygame and save PNGs atomically; the maps preview grid.

Layers, in painting order: grass everywhere, the wall band (every pixel within
``width / 2 + wall_thickness`` of the centre line, pure white), the asphalt (within
``width / 2``, the width where the line is), thin checkpoint marks and the start/finish
chequer. Only walls are pure white: the chequer is black and light grey. No anti-aliasing, so
the image holds a few flat colours (small PNGs, exact wall pixels).

Implements: the study, "Simulator" (a track image whose white border is the wall).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from sim.fileio import atomic_path

GRASS = (58, 128, 62)
ASPHALT = (92, 92, 96)
WALL = (255, 255, 255)
CHEQUER_DARK = (20, 20, 20)
CHEQUER_LIGHT = (230, 230, 230)
CHECKPOINT_MARK = (150, 150, 70)
STAMP_SPACING = 4.0
"""Disc centres every 4 px: the union's edge deviates from a true offset curve by < 0.1 px."""


def _pygame():
    import pygame

    return pygame


def stamp_band(
    surface, centre: np.ndarray, radius: np.ndarray, colour: tuple[int, int, int]
) -> None:
    """Paint every pixel within ``radius[i]`` of centre-line point i (discs along the line)."""
    pygame = _pygame()
    step = float(np.mean(np.linalg.norm(np.diff(centre, axis=0), axis=1)))
    every = max(1, int(STAMP_SPACING // step))
    for (x, y), r in zip(centre[::every], radius[::every], strict=True):
        pygame.draw.circle(surface, colour, (float(x), float(y)), float(r))


def draw_chequer(surface, finish: np.ndarray, heading: np.ndarray, width: float) -> None:
    """Two rows of black / light grey squares across the road at the finish point."""
    pygame = _pygame()
    normal = np.array([-heading[1], heading[0]])
    count = max(2, int(round(width / 14)))
    size = (width - 2) / count
    for row in (-1, 0):
        for col in range(count):
            a, b = -(width - 2) / 2 + col * size, row * size
            corners = [
                finish + normal * u + heading * v
                for u, v in ((a, b), (a + size, b), (a + size, b + size), (a, b + size))
            ]
            colour = CHEQUER_DARK if (row + col) % 2 == 0 else CHEQUER_LIGHT
            pygame.draw.polygon(surface, colour, [tuple(map(float, c)) for c in corners])


def draw_track(
    centre: np.ndarray,
    widths: np.ndarray,
    wall_thickness: float,
    size: tuple[int, int],
    finish: np.ndarray,
    heading: np.ndarray,
    checkpoint_marks: Sequence[tuple[np.ndarray, np.ndarray]] = (),
):
    """The track image as a pygame Surface (needs no display).

    Args:
        centre: closed centre line (N, 2), evenly sampled, pixels.
        widths: road width at each centre-line point.
        wall_thickness: wall band thickness on each side.
        size: image (width, height).
        finish: the finish point on the centre line.
        heading: unit driving direction at the finish point.
        checkpoint_marks: segments (a, b) painted thinly across the road at checkpoints.

    Implements: the study, "Simulator" (a track image whose white border is the wall).
    """
    pygame = _pygame()
    surface = pygame.Surface(size)
    surface.fill(GRASS)
    stamp_band(surface, centre, widths / 2 + wall_thickness, WALL)
    stamp_band(surface, centre, widths / 2, ASPHALT)
    for a, b in checkpoint_marks:
        pygame.draw.line(surface, CHECKPOINT_MARK, tuple(map(float, a)), tuple(map(float, b)), 3)
    draw_chequer(surface, finish, heading, float(widths[0]))
    return surface


def wall_mask(surface) -> np.ndarray:
    """Boolean (height, width) array, True on pure-white pixels."""
    rgb = _pygame().surfarray.pixels3d(surface)
    return np.ascontiguousarray(np.all(rgb == np.asarray(WALL), axis=2).T)


def save_png_atomic(surface, path: str | Path) -> Path:
    """Write a Surface as PNG through a temporary file in the same folder, then os.replace."""
    with atomic_path(path, suffix=".png") as tmp:
        _pygame().image.save(surface, tmp)
    return Path(path)


def aspect_lines(aspects: dict) -> list[str]:
    """Two short caption lines summarising a track's five aspects."""
    return [
        f"{aspects['total_distance']:.0f} px lap, width {aspects['track_width']:.0f} px",
        f"{aspects['straight_sections']} straights, {aspects['turn_sections']} turns, "
        f"sharpness {aspects['turn_sharpness']:.0f} deg/100 px",
    ]


def draw_preview(
    entries: Sequence[tuple[str, object, dict]],
    columns: int = 3,
    thumb: tuple[int, int] = (480, 270),
):
    """A grid of track thumbnails, each captioned with its name and measured aspects.

    Args:
        entries: (name, track Surface, aspects) per track, in display order.
        columns: thumbnails per row.
        thumb: thumbnail size in pixels.
    """
    pygame = _pygame()
    pygame.font.init()
    font = pygame.font.Font(None, 22)
    caption_h, pad = 62, 8
    rows = -(-len(entries) // columns)
    cell_w, cell_h = thumb[0] + 2 * pad, thumb[1] + caption_h + 2 * pad
    sheet = pygame.Surface((columns * cell_w, rows * cell_h))
    sheet.fill((32, 32, 36))
    for k, (name, surface, aspects) in enumerate(entries):
        x, y = (k % columns) * cell_w + pad, (k // columns) * cell_h + pad
        sheet.blit(pygame.transform.smoothscale(surface, thumb), (x, y))
        for j, line in enumerate([name, *aspect_lines(aspects)]):
            colour = (240, 240, 240) if j == 0 else (200, 200, 200)
            sheet.blit(font.render(line, False, colour), (x + 2, y + thumb[1] + 4 + 19 * j))
    return sheet
