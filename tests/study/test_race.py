"""``study race``: several agents on one track, one colour each, a legend with laps and lap times,
recorded headless to a GIF."""

import re

import numpy as np
import pytest
from PIL import Image

import sim
from qlearn import QConfig
from sim.baselines import follow_walls
from sim.render import CAR_COLORS
from study.agents import q_agent, wall_follower_agent
from study.q_state import STUDY_STATE
from study.race import Racer, agent_name, frame_count, legend_lines, load_racers, run_race

SLOW_DOWN = 3  # sim.actions.STUDY_ACTIONS: 3 is "slow down"


def slow_q_agent():
    """A Q-table whose greedy action is always "slow down": a car that keeps 10 px per step."""
    cfg = QConfig()
    learner = cfg.make_learner(6, discretizer=STUDY_STATE.discretizer())
    learner.q[..., SLOW_DOWN] = 1.0
    return q_agent(learner)


@pytest.mark.slow
def test_race_records_a_gif_of_every_fourth_step_and_prints_each_agents_laps(
    q_run, neat_run, tmp_path, capsys, run_cli
):
    gif = tmp_path / "race.gif"
    code = run_cli(["race", "--map", "map1_loop", "--agents", q_run, neat_run, "wall",
                    "--record", gif, "--max-steps", 30])  # fmt: skip
    assert code == 0
    out = capsys.readouterr().out
    steps = int(re.search(r"race on map1_loop: (\d+) steps", out).group(1))
    assert 1 <= steps <= 30
    with Image.open(gif) as im:
        assert im.format == "GIF"
        # step 0, steps 4, 8, ..., and the last step when it is not a multiple of 4
        assert im.n_frames == 1 + steps // 4 + (steps % 4 > 0) == frame_count(steps)
        assert im.size[0] == 960
    lines = re.findall(r"^  (.+) \((\w+)\): laps (\d+)/3, last lap (.+)$", out, re.M)
    assert q_run.name == neat_run.name == "run"  # two run folders of the same name
    assert [(name, kind) for name, kind, _, _ in lines] == [
        ("run", "qlearn"), ("run #2", "neat"), ("wall follower", "baseline"),
    ]  # fmt: skip


def test_legend_lines_show_laps_last_lap_time_and_state():
    racers = [Racer(n, wall_follower_agent(), c) for n, c in zip("abc", CAR_COLORS)]
    info = {
        "laps": np.array([2, 0, 1]),
        "lap_time": np.array([310, -1, 295]),
        "crashed": np.array([False, True, False]),
        "finished": np.array([True, False, False]),
    }
    assert legend_lines(racers, info, laps=2) == [
        "a (baseline): laps 2/2, last lap 310 steps  FINISHED",
        "b (baseline): laps 0/2, last lap -  CRASHED",
        "c (baseline): laps 1/2, last lap 295 steps",
    ]


def solo_lap_time(track, max_steps):
    """The wall follower's first lap time driving alone on RaceEnv."""
    env = sim.RaceEnv(track, max_steps=max_steps, max_laps=1)
    obs, info = env.reset()
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(int(follow_walls(obs)[0]))
        done = terminated or truncated
    return info["laps"], info["lap_time"]


@pytest.mark.slow
def test_a_racer_laps_as_it_does_alone_and_the_legend_says_so():
    track = sim.load_track("map1_loop")
    laps, lap_time = solo_lap_time(track, 600)
    assert laps == 1 and lap_time > 0
    racers = [Racer("wall", wall_follower_agent(), CAR_COLORS[0]),
              Racer("slow", slow_q_agent(), CAR_COLORS[1])]  # fmt: skip
    result = run_race(racers, track, laps=1, max_steps=600, every=100)
    assert result.info["laps"][0] == 1 and result.info["lap_time"][0] == lap_time
    done = f"wall (baseline): laps 1/1, last lap {lap_time} steps  FINISHED"
    assert result.legends[-1][0] == done
    assert result.legends[0][0] == "wall (baseline): laps 0/1, last lap -"
    assert len(result.frames) == len(result.legends) == frame_count(result.steps, 100)


@pytest.mark.slow
def test_each_car_is_drawn_in_its_own_colour_where_it_is():
    track = sim.load_track("map1_loop")
    racers = [Racer("wall", wall_follower_agent(), CAR_COLORS[0]),
              Racer("slow", slow_q_agent(), CAR_COLORS[1])]  # fmt: skip
    result = run_race(racers, track, laps=1, max_steps=12, every=12)
    x, y = result.info["x"], result.info["y"]
    assert not result.info["crashed"].any()
    assert abs(x[0] - x[1]) + abs(y[0] - y[1]) > 60  # the cars have separated
    with Image.open(track.image_path) as im:
        background = np.asarray(im.convert("RGB"))
    frame = result.frames[-1]
    for i in range(2):
        px, py = int(x[i]), int(y[i])
        assert tuple(frame[py, px]) == CAR_COLORS[i]
        assert tuple(frame[py, px]) != tuple(background[py, px])
    first = result.frames[0]
    assert not np.array_equal(first, frame)  # the cars moved between the two frames


def test_agent_names_and_bad_agents(tmp_path, q_run, capsys, run_cli):
    assert agent_name("wall") == agent_name("baseline") == "wall follower"
    assert agent_name("runs/neat-map1-s0") == "neat-map1-s0"
    assert agent_name("runs/neat-map1-s0/best_genome.json") == "neat-map1-s0"
    assert agent_name("my/q.npz") == "q"
    racers = load_racers([str(q_run), str(q_run), "wall"])
    assert [r.name for r in racers] == [q_run.name, f"{q_run.name} #2", "wall follower"]
    assert [r.color for r in racers] == CAR_COLORS[:3]
    missing = tmp_path / "nope.npz"
    assert run_cli(["race", "--agents", "wall", missing, "--record", tmp_path / "r.gif"]) == 2
    assert str(missing) in capsys.readouterr().err
    too_many = ["wall"] * (len(CAR_COLORS) + 1)
    assert run_cli(["race", "--agents", *too_many, "--record", tmp_path / "r.gif"]) == 2
    assert "car colours" in capsys.readouterr().err
    assert not (tmp_path / "r.gif").exists()


@pytest.mark.parametrize("bad", ["0", "-2"])
def test_race_refuses_non_positive_laps(bad, tmp_path, run_cli):
    assert run_cli(["race", "--agents", "wall", "--laps", bad]) == 2


@pytest.mark.slow
def test_without_record_the_race_is_shown_in_a_window(capsys, tmp_path, monkeypatch, run_cli):
    """Under the dummy video driver (tests/conftest.py) the window opens, shows 5 steps, closes."""
    monkeypatch.chdir(tmp_path)
    assert run_cli(["race", "--agents", "wall", "--max-steps", 5]) == 0
    assert "race on map1_loop: 5 steps" in capsys.readouterr().out
    assert list(tmp_path.iterdir()) == []  # nothing recorded
