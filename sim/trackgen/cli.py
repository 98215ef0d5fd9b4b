"""The generator's command line: regenerate the bundled maps, or build a user's spec.

python -m sim.trackgen --all                    # regenerate maps/ and maps/preview.png
python -m sim.trackgen --challenge              # regenerate maps/challenge/
python -m sim.trackgen --aspects                # regenerate maps/aspects/
python -m sim.trackgen --spec my.json --out DIR # your own track
"""

from __future__ import annotations

import argparse
from pathlib import Path

from sim.track import maps_dir
from sim.trackgen.aspects import aspect_tracks
from sim.trackgen.build import generate_track, write_preview, write_track
from sim.trackgen.challenge import challenge_specs
from sim.trackgen.spec import TrackSpecError, load_spec
from sim.trackgen.specs import BUNDLED_SPECS


def regenerate_bundled(out_dir: str | Path | None = None) -> list[Path]:
    """Regenerate the bundled maps and ``preview.png`` (into ``maps/`` by default)."""
    out = Path(out_dir) if out_dir is not None else maps_dir()
    tracks = [generate_track(spec) for spec in BUNDLED_SPECS]
    written = [p for t in tracks for p in write_track(t, out)]
    return written + [write_preview(tracks, out / "preview.png")]


def regenerate_challenge(out_dir: str | Path | None = None) -> list[Path]:
    """Regenerate the challenge set, training then test tracks, and its ``preview.png`` (into
    ``maps/challenge/`` by default)."""
    out = Path(out_dir) if out_dir is not None else maps_dir() / "challenge"
    tracks = [generate_track(s) for split in ("train", "test") for s in challenge_specs(split)]
    written = [p for t in tracks for p in write_track(t, out)]
    return written + [write_preview(tracks, out / "preview.png", columns=4, thumb=(360, 203))]


def regenerate_aspects(out_dir: str | Path | None = None) -> list[Path]:
    """Regenerate the aspects set (``sim.trackgen.aspects``: the base, then each aspect's low
    and high track) and its ``preview.png`` (into ``maps/aspects/`` by default)."""
    out = Path(out_dir) if out_dir is not None else maps_dir() / "aspects"
    tracks = aspect_tracks()
    written = [p for t in tracks for p in write_track(t, out)]
    return written + [write_preview(tracks, out / "preview.png", columns=3, thumb=(360, 240))]


def main(argv: list[str] | None = None) -> int:
    """Command line: ``--all`` for the bundled maps, or ``--spec FILE.json --out DIR``."""
    parser = argparse.ArgumentParser(
        prog="python -m sim.trackgen",
        description="Procedural tracks: regenerate the bundled maps or build your own spec.",
    )
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--all", action="store_true", help="regenerate the bundled maps + preview")
    what.add_argument(
        "--challenge", action="store_true", help="regenerate the challenge set + its preview"
    )
    what.add_argument(
        "--aspects", action="store_true", help="regenerate the aspects set + its preview"
    )
    what.add_argument("--spec", type=Path, help="a track spec JSON file (TrackSpec fields)")
    parser.add_argument(
        "--out", type=Path, help="output folder (default: maps/, maps/challenge/ or maps/aspects/)"
    )
    args = parser.parse_args(argv)
    if args.spec is not None and args.out is None:
        parser.error("--spec needs --out DIR")
    try:
        if args.all:
            written = regenerate_bundled(args.out)
        elif args.challenge:
            written = regenerate_challenge(args.out)
        elif args.aspects:
            written = regenerate_aspects(args.out)
        else:
            spec = load_spec(args.spec)
            try:
                track = generate_track(spec)
            except TrackSpecError as exc:
                raise TrackSpecError(f"{args.spec}: {exc}") from exc
            if (args.out / f"{track.spec.name}.json").resolve() == args.spec.resolve():
                parser.error(f"writing {args.spec} would overwrite the spec; use another --out")
            written = list(write_track(track, args.out))
    except TrackSpecError as exc:
        parser.exit(2, f"error: {exc}\n")
    for path in written:
        print(path)
    return 0
