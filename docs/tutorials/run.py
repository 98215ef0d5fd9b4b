"""Run the tutorials' code: every ```python block of a chapter, in order, in one namespace.

    python docs/tutorials/run.py                      # all; pictures into docs/tutorials/img
    python docs/tutorials/run.py 03 --img-dir /tmp/p  # chapter 03 only, pictures elsewhere

Each chapter runs in a fresh temporary working folder (so it can write files without leaving
any behind), headless (no window, matplotlib's Agg backend), with ``TUTORIAL_IMG_DIR`` set to
the picture folder: that is where the chapters' code saves the PNGs the text shows, so the
committed pictures are the ones the code made. A failing block's traceback names the chapter's
Markdown file and the line in it. ``tests/test_tutorials.py`` runs this on every chapter.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
BLOCK = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def chapters() -> list[Path]:
    """The chapters, in reading order (``NN-name.md``)."""
    return sorted(HERE.glob("[0-9][0-9]-*.md"))


def python_blocks(path: Path) -> list[tuple[int, str]]:
    """Every ```python block of a Markdown file as ``(first line number, code)``."""
    text = path.read_text(encoding="utf-8")
    return [(text.count("\n", 0, m.start(1)) + 1, m.group(1)) for m in BLOCK.finditer(text)]


def run_chapter(path: Path, img_dir: Path) -> float:
    """Execute one chapter's blocks in one namespace, in a temporary working folder; return
    the seconds it took."""
    img_dir.mkdir(parents=True, exist_ok=True)
    os.environ["TUTORIAL_IMG_DIR"] = str(img_dir.resolve())
    namespace: dict = {"__name__": "__main__"}
    start, cwd = time.perf_counter(), os.getcwd()
    with tempfile.TemporaryDirectory(prefix="tutorial-") as work:
        os.chdir(work)
        try:
            for line, code in python_blocks(path):
                # padding keeps the line numbers of the Markdown file in tracebacks
                exec(compile("\n" * (line - 1) + code, str(path), "exec"), namespace)
        finally:
            os.chdir(cwd)
    return time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("only", nargs="*", help="chapter numbers or names to run (default all)")
    parser.add_argument("--img-dir", type=Path, default=HERE / "img", help="where pictures go")
    args = parser.parse_args(argv)
    for name, value in (("SDL_VIDEODRIVER", "dummy"), ("MPLBACKEND", "Agg")):
        os.environ.setdefault(name, value)
    sys.path.insert(0, str(ROOT))
    wanted = tuple(args.only)
    chosen = [c for c in chapters() if not wanted or c.name.startswith(wanted)]
    if not chosen:
        parser.error(f"no chapter matches {args.only}; chapters: {[c.name for c in chapters()]}")
    for chapter in chosen:
        print(f"{chapter.name}: {run_chapter(chapter, args.img_dir):.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
