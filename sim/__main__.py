"""``python -m sim``: a headless drive on a bundled map that writes a PNG (and optionally a GIF);
``python -m sim check TRACK.json [MORE.json ...]``: every problem of each track file.

The hand-written wall follower (``sim.baselines.follow_walls``) drives; the picture shows the track,
the car's path, its final radars, the checkpoints and the finish line.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import sim
from sim.baselines import follow_walls
from sim.car import CRASH_TESTS, MAX_STEPS, CarParams
from sim.centreline import centre_line, lap_length
from sim.render import save_gif, save_png


def check(argv: list[str]) -> int:
    """``check``: load each track with every check; print "ok" and a summary, or every problem.
    Exit status 1 when any track has a problem."""
    parser = argparse.ArgumentParser(
        prog="python -m sim check",
        description="Check track files (JSON sidecar + image): print every problem of each.",
    )
    parser.add_argument("tracks", nargs="+", help="track .json paths or bundled map names")
    parser.add_argument(
        "--crash-test",
        choices=CRASH_TESTS,
        default=CarParams().crash_test,
        help="the car's crash rule; thin walls matter only with 'corners' (default: %(default)s)",
    )
    args = parser.parse_args(argv)
    params = CarParams(crash_test=args.crash_test)
    status = 0
    for name in args.tracks:
        try:
            track = sim.load_track(name, params)
        except sim.TrackError as exc:
            print(exc)
            status = 1
            continue
        width = track.aspects.get("track_width")
        print(
            f"{name}: ok: lap {lap_length(centre_line(track)):.0f} px, width {width:.0f} px,"
            f" {len(track.checkpoints)} checkpoints"
        )
    return status


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["check"]:
        return check(argv[1:])
    parser = argparse.ArgumentParser(
        prog="python -m sim",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--map", default=None, help="bundled map name or track .json path")
    parser.add_argument(
        "--steps", type=int, default=MAX_STEPS, help=f"maximum steps (default {MAX_STEPS})"
    )
    parser.add_argument("--out", type=Path, default=Path("drive.png"), help="PNG to write")
    parser.add_argument("--gif", type=Path, default=None, help="also write an animated GIF")
    parser.add_argument("--list", action="store_true", help="list the bundled maps and exit")
    args = parser.parse_args(argv)
    if args.list:
        for name in sim.list_tracks():
            print(name)
        return 0
    try:
        track = sim.load_track(args.map or sim.list_tracks()[0])
    except sim.TrackError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    env = sim.RaceEnv(track, max_steps=args.steps, render_mode="rgb_array")
    obs, info = env.reset(seed=0)
    frames = [env.render()] if args.gif else []
    total = 0.0
    terminated = truncated = False
    while not (terminated or truncated):
        obs, reward, terminated, truncated, info = env.step(int(follow_walls(obs)[0]))
        total += reward
        if args.gif and info["steps"] % 10 == 0:
            frames.append(env.render())
    save_png(env.render(), args.out)
    if args.gif:
        save_gif(frames, args.gif)
    ending = "crashed" if terminated else "time limit"
    print(
        f"{track.name}: {info['steps']} steps ({ending}), distance {info['distance']:.0f} px, "
        f"checkpoints {info['checkpoints']}, laps {info['laps']}, return {total:.1f}"
    )
    print(f"wrote {args.out}" + (f" and {args.gif}" if args.gif else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
