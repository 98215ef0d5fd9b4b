"""``study race``: several saved agents on one track at once, one car and one colour each.

Every agent (a NEAT genome, a Q-table, a run folder, or ``wall`` / ``baseline`` for the
hand-written wall follower) drives its own car on one ``sim.BatchRace``. The cars do not
collide: each follows exactly the drive it would have alone (``BatchRace`` agrees with
``RaceEnv`` car for car), so a race is a side-by-side replay of solo drives. All cars start
from the track's start pose; a car stops when it crashes or has finished ``laps`` laps, and
the race ends when every car has stopped or after ``max_steps`` steps. The race's action set is
every racer's actions (``Agent.actions``) together; each car drives its own agent's set.

The legend (``legend_lines``) names each car's agent with its laps and its last lap time, in
the car's colour; the race is shown in a window or recorded headless to a GIF.

Implements: watching the study's two learners (and the yardstick) drive together.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import sim
from sim import MAX_STEPS
from sim.render import CAR_COLORS, Renderer, batch_views, save_gif
from study.agents import Agent, AgentFileError, load_agent, wall_follower_agent
from study.presets import DEFAULT_LAPS

WALL_FOLLOWER = ("wall", "baseline")
"""Agent names that mean the wall follower ``sim.baselines.follow_walls`` instead of a file."""

GENERIC_STEMS = ("best_genome", "qtable")
"""File names that say nothing about the run: such an agent is named after its folder."""

FRAME_EVERY = 4
"""A recorded race keeps one frame every this many steps (and the first and last)."""


@dataclass
class Racer:
    """One car of a race: who drives it and in which colour."""

    name: str
    agent: Agent
    color: tuple[int, int, int]


def agent_name(spec: str) -> str:
    """A short name for the agent given as ``spec`` on the command line."""
    if spec in WALL_FOLLOWER:
        return "wall follower"
    path = Path(spec)
    if path.suffix and path.stem in GENERIC_STEMS and path.parent.name:
        return path.parent.name
    return path.stem if path.suffix else path.name


def load_racers(specs: Sequence[str]) -> list[Racer]:
    """The racers for agent specs (files, run folders, ``wall`` or ``baseline``).

    Raises:
        AgentFileError: an agent cannot be loaded (the message names it), none is given,
            or there are more agents than car colours.
    """
    if not specs:
        raise AgentFileError("a race needs at least one agent")
    if len(specs) > len(CAR_COLORS):
        raise AgentFileError(
            f"{len(specs)} agents, but a race has {len(CAR_COLORS)} car colours; race fewer"
        )
    racers, seen = [], {}
    for i, spec in enumerate(specs):
        spec = str(spec)
        agent = wall_follower_agent() if spec in WALL_FOLLOWER else load_agent(spec)
        name = agent_name(spec)
        seen[name] = seen.get(name, 0) + 1
        if seen[name] > 1:
            name = f"{name} #{seen[name]}"
        racers.append(Racer(name, agent, CAR_COLORS[i]))
    return racers


def legend_lines(racers: Sequence[Racer], info: dict, laps: int) -> list[str]:
    """One legend line per car: its agent, laps done of ``laps``, last lap time, state.

    ``info`` is a ``BatchRace`` info dict (arrays over cars).
    """
    lines = []
    for i, r in enumerate(racers):
        last = int(info["lap_time"][i])
        lap_time = f"{last} steps" if last >= 0 else "-"
        state = "  CRASHED" if info["crashed"][i] else "  FINISHED" if info["finished"][i] else ""
        lines.append(
            f"{r.name} ({r.agent.kind}): laps {int(info['laps'][i])}/{laps}, "
            f"last lap {lap_time}{state}"
        )
    return lines


def frame_count(steps: int, every: int = FRAME_EVERY) -> int:
    """Frames a recorded race of ``steps`` steps keeps: step 0, every ``every``-th, the last."""
    return 1 + steps // every + (1 if steps % every else 0)


@dataclass
class RaceResult:
    """What a race did: its length, its recorded frames, each car's final info."""

    steps: int
    frames: list[np.ndarray]
    legends: list[list[str]]
    info: dict


def run_race(
    racers: Sequence[Racer],
    track: sim.Track,
    *,
    laps: int = DEFAULT_LAPS,
    max_steps: int = MAX_STEPS,
    record: bool = True,
    window: bool = False,
    every: int = FRAME_EVERY,
) -> RaceResult:
    """Drive every racer's car until all have stopped or ``max_steps`` steps have passed.

    With ``record`` the frames of steps 0, ``every``, 2 ``every``, ... and the last step are
    kept (``frame_count``), each with the legend it shows (``legends``); with ``window`` every
    step is shown in a pygame window at the simulator's frame rate.
    """
    moves = tuple(dict.fromkeys(a for r in racers for a in r.agent.actions))  # every set's
    own = [np.array([moves.index(a) for a in r.agent.actions]) for r in racers]
    env = sim.BatchRace(track, len(racers), actions=moves, max_steps=max_steps, max_laps=laps)
    obs, info = env.reset()
    renderer = Renderer(env.track, env.params, window=window) if record or window else None
    frames: list[np.ndarray] = []
    legends: list[list[str]] = []

    def show(step: int, keep: bool) -> None:
        if renderer is None or not (keep or window):
            return
        lines = legend_lines(racers, info, laps)
        frame = renderer.draw(
            batch_views(env),
            hud=f"{env.track.name}  step {step}",
            show_radars=False,
            fps=sim.RaceEnv.metadata["render_fps"] if window else None,
            as_array=keep,
            legend=[(text, r.color) for text, r in zip(lines, racers)],
        )
        if keep:
            frames.append(frame)
            legends.append(lines)

    step = 0
    try:
        show(0, record)
        while step < max_steps and env.running.any():
            actions = np.array([own[i][r.agent.act(obs[i])] for i, r in enumerate(racers)],
                               np.int64)  # fmt: skip
            obs, _, _, _, info = env.step(actions)
            step += 1
            last = step == max_steps or not env.running.any()
            show(step, record and (step % every == 0 or last))
    finally:
        if renderer is not None:
            renderer.close()
    return RaceResult(step, frames, legends, info)


def race(
    specs: Sequence[str],
    track_name: str,
    *,
    record: Path | None = None,
    max_steps: int = MAX_STEPS,
    laps: int = DEFAULT_LAPS,
) -> int:
    """``study race``: load the agents, race them, write the GIF or show the window."""
    racers = load_racers(specs)
    track = sim.load_track(track_name)
    result = run_race(racers, track, laps=laps, max_steps=max_steps, record=record is not None,
                      window=record is None)  # fmt: skip
    if record is not None:
        save_gif(result.frames, record, fps=15, max_width=960)
        print(f"wrote {record} ({len(result.frames)} frames)")
    print(f"race on {track.name}: {result.steps} steps")
    for line in legend_lines(racers, result.info, laps):
        print(f"  {line}")
    return 0
