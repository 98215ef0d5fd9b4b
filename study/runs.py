"""Run folders: every command writes into its own folder, never over an existing one.

A run folder holds ``run.json`` (the command, its arguments, the seed, the configuration and the
versions of Python and the libraries), and whatever results the command produces. All files are
written atomically (temp file + ``os.replace``) so an interrupted run never leaves half a file.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import platform
import re
import subprocess
import sys
import time
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from sim.fileio import atomic_write_bytes
from study import runlock
from study.presets import DEFAULT_PRESET, LEARNING_SIGNALS


class RunFolderError(ValueError):
    """An output folder that cannot be used (it exists, or it is not a run folder)."""


def write_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` to ``path`` through a temp file in the same folder and ``os.replace``
    (``sim.fileio``: ordinary permissions, nothing half-written)."""
    return atomic_write_bytes(path, data.encode("utf-8") if isinstance(data, str) else data)


def write_json(path: str | Path, obj: Any) -> Path:
    """``obj`` as JSON in ``path``, atomically: indented, except that a list of records (a
    run's ``train.json``, ``generations.json``) has one record per line.

    ``json.dumps`` with ``indent`` runs the pure-Python encoder; one compact record per line
    runs the C one, five to ten times faster on a 30,000-episode log, and reads as well."""
    if isinstance(obj, list) and obj and all(isinstance(item, dict) for item in obj):
        lines = (json.dumps(item, default=_jsonable) for item in obj)
        return write_atomic(path, "[\n" + ",\n".join(lines) + "\n]\n")
    return write_atomic(path, json.dumps(obj, indent=2, sort_keys=False, default=_jsonable) + "\n")


def write_csv(path: str | Path, rows: Iterable[Mapping[str, Any]]) -> Path:
    rows = list(rows)
    buf = io.StringIO()
    if rows:
        fields = list(dict.fromkeys(k for row in rows for k in row))  # first-seen order
        writer = csv.DictWriter(buf, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)
    return write_atomic(path, buf.getvalue())


def _jsonable(value: Any) -> Any:
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, Path):
        return str(value)
    return str(value)


def versions() -> dict[str, str]:
    """Versions of Python, the libraries and (when run from a checkout) the git commit.

    matplotlib's is read from its installed metadata: importing it only to ask costs a run
    that draws no figures about 0.13 s."""
    from importlib import metadata

    import numpy
    import pygame

    import study

    out = {
        "python": platform.python_version(),
        "numpy": numpy.__version__,
        "matplotlib": metadata.version("matplotlib"),
        "pygame": pygame.version.ver,
        "study": study.__version__,
        "platform": platform.platform(),
    }
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=Path(__file__).resolve().parent,
            capture_output=True,
            text=True,
            timeout=5,
        )
        if commit.returncode == 0:
            out["git_commit"] = commit.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    return out


def safe_name(text: str) -> str:
    """``text`` as a single folder name: a track's path becomes its file's stem, and every
    run of characters other than letters, digits, ``.``, ``_`` and ``-`` becomes ``_``, so a
    track named ``x/../../escaped`` can never place a run folder outside its parent."""
    if text.lower().endswith(".json"):
        text = Path(text).stem
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("._-") or "track"


def default_run_dir(command: str, label: str, seed: int | None) -> Path:
    """``runs/<command>-<label>[-s<seed>]-<time>``, ``label`` made a safe name."""
    stamp = time.strftime("%Y%m%d-%H%M%S")
    seed_part = f"-s{seed}" if seed is not None else ""
    return Path("runs") / f"{command}-{safe_name(label)}{seed_part}-{stamp}"


def prepare_run_dir(out: Path, resume: bool = False, command: str | None = None) -> Path:
    """Create a fresh run folder, or accept an existing one only when resuming; either way
    take its lock (``study.runlock``) for this process.

    A fresh folder is created exclusively (an existing empty folder is accepted), and it must
    still hold nothing once locked, so two runs started into one ``--out`` never both run.

    Raises:
        RunFolderError: ``out`` is a file or a dangling symbolic link, or exists and is not
            empty (and we are not resuming), or we are resuming and ``out`` holds no
            ``run.json`` or a run of another command, or another process holds the lock.
    """
    out = Path(out)
    if out.is_symlink() and not out.exists():  # exists() follows the link: False for a loop
        raise RunFolderError(
            f"output folder {out} is a symbolic link that leads nowhere (a loop or a missing "
            "target); choose another --out"
        )
    if out.exists() and not out.is_dir():
        raise RunFolderError(f"output folder {out} is a file, not a folder; choose another --out")
    if resume:
        if not (out / "run.json").is_file():
            raise RunFolderError(f"--resume {out}: not a run folder (no run.json in it)")
        started_by = read_run_info(out).get("command")
        if command is not None and started_by != command:
            raise RunFolderError(
                f"--resume {out}: that folder holds a `study {started_by}` run, "
                f"not a `study {command}` one"
            )
        lock_folder(out, f"--resume {out}")
        remove_stale_temps(out)
        return out
    _refuse_non_empty(out)
    try:
        out.mkdir(parents=True)
    except FileExistsError:
        pass  # an empty folder (checked above) may be used
    lock_folder(out, f"--out {out}")
    try:
        _refuse_non_empty(out)  # another run may have claimed it between our check and lock
    except RunFolderError:
        runlock.release(out)
        raise
    return out


def open_run_folder(
    command: str,
    out: Path | None,
    *,
    resume: bool = False,
    label: str = "",
    seed: int | None = None,
    options: Mapping[str, Any] | None = None,
    **recorded: Any,
) -> Path:
    """The folder a command works in, locked for this process: every command (``study
    qlearn``, ``neat``, ``compare``, ``sensitivity``) opens its folder here.

    Resuming, ``out`` must hold a run of ``command`` (``prepare_run_dir``); what else the run
    keeps is its own check (``study.q_run.resumed_qconfig``, ``study.neat_run.resumed_config``,
    ``study.compare.refuse_changed_settings``, ``study.sensitivity.extended_design``). A new
    run gets ``out``, or ``runs/<command>-<label>[-s<seed>]-<time>`` when None
    (``default_run_dir``), and its ``run.json`` records ``options`` (the command's options,
    which ``apply_resume`` reads back) and the ``recorded`` extras.

    Raises:
        RunFolderError: as ``prepare_run_dir``.
    """
    if resume:
        if out is None:
            raise RunFolderError(f"resuming a `study {command}` run needs its folder")
        return prepare_run_dir(out, resume=True, command=command)
    out = prepare_run_dir(out or default_run_dir(command, label, seed))
    write_run_info(out, command, options or {}, **recorded)
    return out


_TEMP_NAME = re.compile(r"^\..+\.[a-z0-9_]{8}\.[A-Za-z0-9]+$")
"""The temporary files of the atomic writers (``.NAME.<8 random characters>.<suffix>``, the
names ``neatlite.fileio``, ``qlearn.fileio`` and ``sim.fileio`` give them; also those of the
``tempfile.mkstemp(prefix=".NAME.")`` they once used)."""


def remove_stale_temps(out: Path) -> list[Path]:
    """Delete the temporary files a killed run left in its folder (a write interrupted before
    its ``os.replace``); called on resume, under the folder's lock, so no writer is running."""
    stale = [p for p in out.rglob(".*") if p.is_file() and _TEMP_NAME.match(p.name)]
    for path in stale:
        path.unlink(missing_ok=True)
    return stale


def _refuse_non_empty(out: Path) -> None:
    if out.is_dir() and any(p.name != runlock.LOCK_NAME for p in out.iterdir()):
        raise RunFolderError(
            f"output folder {out} already exists and is not empty; choose another --out, "
            f"or continue it with --resume {out}"
        )


def lock_folder(out: Path, what: str) -> None:
    """Take ``out``'s run lock for this process, or raise ``RunFolderError`` naming ``what``."""
    try:
        runlock.acquire(out)
    except runlock.RunLockedError as exc:
        raise RunFolderError(f"{what}: {exc}") from None


def copy_report(report: Path, target: str | Path) -> Path:
    """Copy a report and the figures beside it (``fig_*.png``) into ``target``
    (``--report-dir``)."""
    import shutil

    target = Path(target)
    target.mkdir(parents=True, exist_ok=True)
    for f in [report, *Path(report).parent.glob("fig_*.png")]:
        shutil.copy2(f, target / f.name)
    return target


def job_dir(out: Path, learner: str, map_name: str, seed: int) -> Path:
    """The folder of one run of a comparison: ``<out>/runs/<learner>-<map>-s<seed>`` (the map's
    name made safe: a track's path gives its file's stem, ``study.runs.safe_name``)."""
    return out / "runs" / f"{learner}-{safe_name(map_name)}-s{seed}"


DEFAULTS = {
    "seed": 0,
    "preset": DEFAULT_PRESET,
    "map": "map1_loop",
    "maps": "all",
    "tracks": "bundled",
}
"""Defaults applied after a ``--resume`` has filled in the run's own settings (options left
out on the command line are None until then, so a resumed run keeps what it was started with)."""


def apply_resume(args) -> argparse.Namespace:
    """Fill options left out on the command line from the resumed run's ``run.json``, then
    apply the defaults. Options given again on the command line win (e.g. more episodes).

    Raises:
        RunFolderError: ``--resume`` names no run folder, or one of another command.
    """
    if getattr(args, "resume", None) is not None:
        open_run_folder(args.command, args.resume, resume=True)  # checked and locked
        saved = read_run_info(args.resume).get("args", {})
        for key, value in saved.items():
            if key in ("resume", "out", "command") or not hasattr(args, key):
                continue
            if getattr(args, key) is None:
                setattr(args, key, Path(value) if key == "config" and value else value)
    for key, value in DEFAULTS.items():
        if hasattr(args, key) and getattr(args, key) is None:
            setattr(args, key, value)
    fitness, reward = LEARNING_SIGNALS[getattr(args, "preset", None) or DEFAULT_PRESET]
    if hasattr(args, "fitness") and args.fitness is None:
        args.fitness = fitness
    if hasattr(args, "reward") and args.reward is None:
        args.reward = reward
    return args


def draws_figures(args) -> bool:
    """Does this command draw its runs' figures? Yes unless ``--no-figures`` (or, for
    ``study compare``, ``--no-run-figures``) was given, now or when the run started (its
    ``run.json``; ``apply_resume`` fills it in)."""
    return getattr(args, "figures", None) is not False


def write_run_info(out: Path, command: str, args: Mapping[str, Any], **extra: Any) -> Path:
    info = {
        "command": command,
        "argv": list(args.get("argv", sys.argv[1:])),  # study.cli.main's, or the process's
        "args": {k: v for k, v in args.items() if k not in ("func", "argv")},
        "versions": versions(),
        "started": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        **extra,
    }
    return write_json(out / "run.json", info)


_REQUIRED = object()


def read_json_file(path: Path, what: str, missing: Any = _REQUIRED) -> Any:
    """The JSON value in the run-folder file ``path`` (``missing`` when there is no such file,
    if given).

    Raises:
        RunFolderError: naming the file and ``what`` it holds, when it cannot be read or parsed.
    """
    if missing is not _REQUIRED and not path.is_file():
        return missing
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise RunFolderError(f"{path}: cannot read {what}: {exc}") from exc


def read_run_info(out: Path) -> dict[str, Any]:
    """The run's ``run.json`` (a JSON object).

    Raises:
        RunFolderError: naming the file, when it cannot be read or is not a JSON object.
    """
    path = Path(out) / "run.json"
    info = read_json_file(path, "run info")
    if not isinstance(info, dict):
        raise RunFolderError(f"{path}: run info must be a JSON object, got a {type(info).__name__}")
    return info


WALL_TIME_FILE = "wall_time.json"
"""A study folder's wall time: one entry (seconds) per invocation that worked on it."""


def read_wall_times(out: Path) -> list[float]:
    """The wall time of every earlier invocation on the folder ``out`` (``wall_time.json``;
    an empty list when there is none).

    Raises:
        RunFolderError: naming the file, when it is not a JSON list of non-negative numbers.
    """
    path = Path(out) / WALL_TIME_FILE
    times = read_json_file(path, "the recorded wall times", missing=[])
    valid = isinstance(times, list) and all(
        isinstance(t, (int, float)) and not isinstance(t, bool) and t >= 0 for t in times
    )
    if not valid:
        raise RunFolderError(f"{path}: must be a list of seconds (numbers >= 0), got {times!r}")
    return [float(t) for t in times]


class StudyClock:
    """The wall time a study folder has cost, summed over every invocation that worked on it.

    ``save`` records this invocation's seconds so far next to the earlier invocations' in
    ``wall_time.json`` (atomically); call it whenever a unit of work finishes. A resumed study's
    ``total`` then counts the time of every invocation before it, each up to its last save (an
    invocation that was killed loses only the time since its last finished unit).
    """

    def __init__(self, out: Path):
        self.out = Path(out)
        self.before = read_wall_times(self.out)
        self.start = time.perf_counter()

    @property
    def elapsed(self) -> float:
        """Seconds of this invocation so far."""
        return time.perf_counter() - self.start

    @property
    def total(self) -> float:
        """Seconds of every invocation, this one included."""
        return sum(self.before) + self.elapsed

    @property
    def invocations(self) -> int:
        """How many invocations worked on the folder, this one included."""
        return len(self.before) + 1

    def save(self) -> None:
        write_json(self.out / WALL_TIME_FILE, [*self.before, round(self.elapsed, 3)])


class Progress:
    """Prints a line every ``every`` units of work with the rate and an ETA.

    The ETA is the time per unit of the work done in this process times the units left to do
    here. Units that take no time here are not counted in the rate: those finished before a
    resume (``resumed_at``), and those that will be reported as they come but were done
    already (``expect_done``: a study's complete or copied runs, reported with ``done=True``).
    """

    def __init__(self, total: int, label: str, every: int = 1, file=None):
        self.total, self.label, self.every = total, label, max(1, every)
        self.start = time.perf_counter()
        self.file = file or sys.stdout
        self.done_before = 0  # units that take no time in this process
        self.done_seen = 0  # ... of which have been reported so far

    def resumed_at(self, done: int) -> None:
        """``done`` units were finished before this process started (a resumed run)."""
        self.done_before = self.done_seen = done

    def expect_done(self, n: int) -> None:
        """``n`` units, done already, will be reported among the others (``update(done=True)``)."""
        self.done_before += n

    def update(self, count: int, message: str = "", done: bool = False) -> None:
        """``count`` units are finished; ``done``: the last of them was done already."""
        self.done_seen += done
        if count % self.every and count != self.total:
            return
        elapsed = time.perf_counter() - self.start
        here = count - self.done_seen  # units done in this process
        left = self.total - self.done_before - here
        # no unit done in this process yet (only copied or resumed ones): no rate to go by
        eta = f"{elapsed / here * left:.0f}s" if here > 0 else "unknown"
        print(
            f"[{self.label}] {count}/{self.total} {message}  elapsed {elapsed:.0f}s  eta {eta}",
            file=self.file,
            flush=True,
        )
