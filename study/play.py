"""``study play``: watch a saved agent drive in a pygame window, or record it as a GIF; and the
maps preview sheet of ``study maps --preview``."""

from __future__ import annotations

import os
from pathlib import Path

import sim
from sim import MAX_STEPS
from sim.render import save_gif
from study.agents import load_agent


def play(agent_path: Path, track_name: str, record: Path | None = None, max_steps=MAX_STEPS) -> int:
    """Drive one episode with a saved agent (on its action set, ``Agent.actions``); with
    ``record`` write a GIF headless instead."""
    agent = load_agent(agent_path)
    track = sim.load_track(track_name)
    if not record:
        check_display()
    mode = "rgb_array" if record else "human"
    env = sim.RaceEnv(track, actions=agent.actions, max_steps=max_steps, render_mode=mode)
    obs, info = env.reset()
    frames = [env.render()] if record else []
    terminated = truncated = False
    try:
        while not (terminated or truncated):
            obs, _, terminated, truncated, info = env.step(agent.act(obs))
            if record and info["steps"] % 4 == 0:
                frames.append(env.render())
    finally:
        env.close()
    if record:
        save_gif(frames, record, fps=15)
        print(f"wrote {record} ({len(frames)} frames)")
    end = "crashed" if terminated else "time limit"
    print(
        f"{agent.kind} agent on {track.name}: {info['steps']} steps ({end}), "
        f"{info['laps']} laps, distance {info['distance']:.0f} px"
    )
    return 0


HEADLESS_DRIVERS = ("offscreen", "dummy")
"""SDL video drivers that show nothing: SDL falls back to them when there is no display."""


def check_display() -> None:
    """Refuse to open a window that nobody can see: when SDL found no display (and the user
    did not choose a headless driver with ``SDL_VIDEODRIVER``), say so and suggest ``--record``.

    Raises:
        ValueError: there is no display.
    """
    import pygame

    if os.environ.get("SDL_VIDEODRIVER"):
        return  # chosen on purpose (the tests' "dummy")
    pygame.display.init()
    driver = pygame.display.get_driver()
    if driver in HEADLESS_DRIVERS:
        pygame.display.quit()
        raise ValueError(
            f"there is no display to show a window on (SDL fell back to its {driver!r} video "
            "driver); record the drive instead: --record drive.gif"
        )


def preview_sheet(names: list[str], path: Path) -> Path:
    """A grid of the maps' images with their names and aspects (matplotlib)."""
    import matplotlib.pyplot as plt
    from PIL import Image

    from study.figures import save_figure

    cols = 3
    rows = (len(names) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.8 * rows), squeeze=False)
    for ax in axes.flat:
        ax.axis("off")
    for ax, name in zip(axes.flat, names):
        t = sim.load_track(name)
        with Image.open(t.image_path) as im:
            ax.imshow(im.convert("RGB"))
        a = t.aspects
        ax.set_title(
            f"{name}\n{a['total_distance']} px, width {a['track_width']}, "
            f"{a['straight_sections']} straights / {a['turn_sections']} turns",
            fontsize=8,
        )
    return save_figure(fig, Path(path))
