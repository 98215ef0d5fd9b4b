"""Drawing the race: the track, car sprites drawn by code, radars, checkpoints, finish line, HUD.

``Renderer`` draws onto an off-screen Surface and returns the frame as an (H, W, 3) uint8 array;
with ``window=True`` it also shows the frame in a normal (never fullscreen) window, scaled to fit
``max_window_width``. pygame's display is initialised only for a window (``pygame.display.init``,
not ``pygame.init``), so "rgb_array" rendering works headless.

``save_png`` and ``save_gif`` write frames atomically (with Pillow, a declared dependency).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sim.car import CarParams, unit_vector
from sim.fileio import atomic_path
from sim.track import Track

CAR_COLORS = [
    (220, 40, 40),
    (40, 110, 230),
    (250, 170, 0),
    (30, 160, 80),
    (160, 60, 200),
    (0, 190, 200),
    (240, 100, 180),
    (130, 80, 30),
]
"""Car ``i`` of a frame is drawn in ``CAR_COLORS[i % len(CAR_COLORS)]`` (grey once crashed)."""
RADAR_COLOR = (0, 200, 255)
TRAIL_COLOR = (255, 120, 0)
CHECKPOINT_COLOR = (255, 215, 0)
NEXT_CHECKPOINT_COLOR = (0, 220, 120)
FINISH_COLOR = (200, 0, 200)


@dataclass
class CarView:
    """What the renderer needs of a car: centre, heading, radar readings, alive or not."""

    center: tuple[float, float]
    angle: int
    radar: Sequence[float]
    alive: bool = True


def batch_views(batch) -> list[CarView]:
    """CarViews of every car of a ``BatchRace``."""
    info = batch.info()
    return [
        CarView((float(x), float(y)), int(a), batch.radars[i].tolist(), bool(alive))
        for i, (x, y, a, alive) in enumerate(zip(info["x"], info["y"], info["angle"], batch.alive))
    ]


def car_sprite(size: int, color: tuple[int, int, int]):
    """A top-down car drawn with pygame primitives, pointing east (angle 0)."""
    import pygame

    surf = pygame.Surface((size, size), pygame.SRCALPHA)
    body = pygame.Rect(int(size * 0.05), int(size * 0.22), int(size * 0.9), int(size * 0.56))
    pygame.draw.rect(surf, color, body, border_radius=max(2, size // 8))
    pygame.draw.rect(surf, (20, 20, 20), body, width=max(1, size // 20), border_radius=size // 8)
    glass = pygame.Rect(int(size * 0.58), int(size * 0.3), int(size * 0.18), int(size * 0.4))
    pygame.draw.rect(surf, (180, 220, 255), glass, border_radius=2)
    for wx in (0.18, 0.68):
        for wy in (0.14, 0.78):
            wheel = pygame.Rect(int(size * wx), int(size * wy), int(size * 0.16), int(size * 0.08))
            pygame.draw.rect(surf, (15, 15, 15), wheel)
    return surf


class Renderer:
    """Draws frames of a track with cars on it.

    Args:
        track: the track to draw.
        params: car parameters (sprite size, radar angles).
        window: open a window and show each frame in it.
        max_window_width: the window is scaled down to at most this width.
    """

    def __init__(
        self,
        track: Track,
        params: CarParams | None = None,
        window: bool = False,
        max_window_width: int = 1280,
    ):
        import pygame

        self.pygame = pygame
        self.track = track
        self.params = params or CarParams()
        self.window = None
        if not pygame.font.get_init():
            pygame.font.init()
        self.font = pygame.font.Font(None, 30)
        self.background = pygame.image.load(str(track.image_path))
        self.canvas = pygame.Surface(self.background.get_size())
        self.sprites = [car_sprite(self.params.size, c) for c in CAR_COLORS]
        self.dead_sprite = car_sprite(self.params.size, (120, 120, 120))
        if window:
            pygame.display.init()
            w, h = self.background.get_size()
            scale = min(1.0, max_window_width / w)
            self.window_size = (int(w * scale), int(h * scale))
            self.window = pygame.display.set_mode(self.window_size)
            pygame.display.set_caption(f"RaceEnv - {track.name}")
            self.clock = pygame.time.Clock()

    def draw(
        self,
        cars: Iterable,
        trail: Sequence[tuple[float, float]] | None = None,
        hud: str = "",
        show_radars: bool = True,
        next_checkpoint: int | None = None,
        fps: int | None = None,
        as_array: bool = True,
        legend: Sequence[tuple[str, tuple[int, int, int]]] = (),
    ) -> np.ndarray | None:
        """Draw one frame; return it as an (H, W, 3) uint8 array (None if not ``as_array``).

        ``legend`` is a list of ``(text, colour)`` lines drawn under the HUD, each after a
        swatch of its colour (``study race`` names each car's agent, laps and lap time there).
        """
        pg = self.pygame
        c = self.canvas
        c.blit(self.background, (0, 0))
        self._draw_course(next_checkpoint)
        if trail is not None and len(trail) > 1:
            pg.draw.lines(c, TRAIL_COLOR, False, [(int(x), int(y)) for x, y in trail], 3)
        for i, car in enumerate(cars):
            self._draw_car(car, i, show_radars)
        if hud:
            text = self.font.render(hud, True, (255, 255, 255), (0, 0, 0))
            c.blit(text, (10, 10))
        if legend:
            self._draw_legend(legend, top=40 if hud else 10)
        if self.window is not None:
            self._show(fps)
        if not as_array:
            return None
        return np.transpose(pg.surfarray.array3d(c), (1, 0, 2)).copy()

    def _draw_course(self, next_checkpoint: int | None) -> None:
        pg, c = self.pygame, self.canvas
        for i, cp in enumerate(self.track.checkpoints):
            color = NEXT_CHECKPOINT_COLOR if i == next_checkpoint else CHECKPOINT_COLOR
            pg.draw.circle(c, color, (int(cp.x), int(cp.y)), int(cp.radius), 2)
            label = self.font.render(str(i), True, color)
            c.blit(label, (int(cp.x) - 6, int(cp.y) - 10))
        (x1, y1), (x2, y2) = self.track.finish_line
        pg.draw.line(c, FINISH_COLOR, (int(x1), int(y1)), (int(x2), int(y2)), 4)

    def _draw_car(self, car, index: int, show_radars: bool) -> None:
        pg, c = self.pygame, self.canvas
        cx, cy = car.center
        if show_radars and car.alive:
            for rel, length in zip(self.params.radar_angles, car.radar):
                dx, dy = unit_vector(car.angle + rel)
                end = (int(cx + dx * length), int(cy + dy * length))
                pg.draw.line(c, RADAR_COLOR, (int(cx), int(cy)), end, 1)
                pg.draw.circle(c, RADAR_COLOR, end, 4)
        sprite = self.sprites[index % len(self.sprites)] if car.alive else self.dead_sprite
        rotated = pg.transform.rotate(sprite, car.angle)
        c.blit(rotated, rotated.get_rect(center=(int(cx), int(cy))))

    def _draw_legend(self, lines: Sequence[tuple[str, tuple[int, int, int]]], top: int) -> None:
        """A black box of ``(text, colour)`` lines, each after a square of its colour."""
        pg, c = self.pygame, self.canvas
        texts = [self.font.render(text, True, (255, 255, 255)) for text, _ in lines]
        row = max(t.get_height() for t in texts) + 6
        width = max(t.get_width() for t in texts) + 44
        pg.draw.rect(c, (0, 0, 0), pg.Rect(10, top, width, row * len(lines) + 8))
        for i, (text, (_, color)) in enumerate(zip(texts, lines)):
            y = top + 6 + i * row
            pg.draw.rect(c, color, pg.Rect(18, y, row - 8, row - 8))
            c.blit(text, (18 + row, y))

    def _show(self, fps: int | None) -> None:
        pg = self.pygame
        for event in pg.event.get():
            if event.type == pg.QUIT:
                self.close()
                raise KeyboardInterrupt("window closed")
        frame = pg.transform.smoothscale(self.canvas, self.window_size)
        assert self.window is not None  # present() is only called with a window
        self.window.blit(frame, (0, 0))
        pg.display.flip()
        if fps:
            self.clock.tick(fps)

    def close(self) -> None:
        if self.window is not None:
            self.pygame.display.quit()
            self.window = None


def save_png(frame: np.ndarray, path: str | Path) -> Path:
    """Write one (H, W, 3) frame as a PNG, atomically."""
    from PIL import Image

    path = Path(path)
    with atomic_path(path) as tmp:
        Image.fromarray(np.asarray(frame, dtype=np.uint8)).save(tmp, format="PNG")
    return path


def save_gif(
    frames: Sequence[np.ndarray], path: str | Path, fps: int = 20, max_width: int = 640
) -> Path:
    """Write frames as an animated GIF (downscaled to ``max_width``), atomically."""
    from PIL import Image

    if not frames:
        raise ValueError("save_gif needs at least one frame")
    path = Path(path)
    images = []
    for frame in frames:
        img = Image.fromarray(np.asarray(frame, dtype=np.uint8))
        if img.width > max_width:
            h = math.ceil(img.height * max_width / img.width)
            img = img.resize((max_width, h))
        images.append(img.convert("P", palette=Image.Palette.ADAPTIVE))
    with atomic_path(path) as tmp:
        images[0].save(
            tmp,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=max(1, round(1000 / fps)),
            loop=0,
        )
    return path
