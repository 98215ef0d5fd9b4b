import numpy as np
from PIL import Image

import sim
from sim.render import Renderer, batch_views, save_gif, save_png


def test_rgb_array_frames_show_the_car_and_change_as_it_moves(oval):
    env = sim.RaceEnv(oval, render_mode="rgb_array")
    env.reset()
    first = env.render()
    for _ in range(5):
        env.step(0)
    second = env.render()
    assert first.shape == (oval.height, oval.width, 3) and first.dtype == np.uint8
    assert (first != second).any()
    # the car's red body is drawn at its centre
    x, y = (int(v) for v in env.car.center)
    assert tuple(second[y, x - 8]) == (220, 40, 40)
    env.close()


def test_batch_frame_and_files(oval, tmp_path):
    batch = sim.BatchRace(oval, 4)
    obs, _ = batch.reset()
    renderer = Renderer(oval)
    frames = []
    for _ in range(3):
        batch.step(np.array([0, 1, 2, 3]))
        frames.append(renderer.draw(batch_views(batch), hud="gen 0"))
    png = save_png(frames[-1], tmp_path / "out" / "frame.png")
    gif = save_gif(frames, tmp_path / "run.gif", fps=10, max_width=240)
    with Image.open(png) as im:
        assert im.size == (oval.width, oval.height)
    with Image.open(gif) as im:
        assert im.n_frames == 3 and im.size[0] == 240
    assert not list(tmp_path.rglob("*.tmp"))


def test_human_mode_opens_a_window_under_the_dummy_driver(oval):
    # SDL_VIDEODRIVER=dummy (tests/conftest.py) lets pygame create a display without a screen
    env = sim.RaceEnv(oval, render_mode="human")
    env.reset()
    env.step(0)
    import pygame

    assert pygame.display.get_init() and pygame.display.get_surface() is not None
    assert env.render() is None  # human mode shows frames, it does not return them
    env.close()
    assert not pygame.display.get_init()
