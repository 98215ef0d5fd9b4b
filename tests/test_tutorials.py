"""The tutorials (``docs/tutorials/NN-*.md``) run as written and show pictures their code made.

Each chapter's ```python blocks run in order, in one namespace, in a temporary folder, headless,
through ``docs/tutorials/run.py``'s ``main``, in a process of its own; the pictures go to a
temporary folder. Then:

* every picture a chapter shows (``![...](img/NAME.png)``) was written by its code in this run,
  and is committed under ``docs/tutorials/img/``; every chapter shows at least one;
* every code reference (``path::symbol``, the notation of ``docs/paper-map.md``) names an
  existing file and symbol, checked by the same resolver as the paper map.
"""

from __future__ import annotations

import importlib.util
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from tests import test_paper_map as paper_map

pytestmark = pytest.mark.slow  # end-to-end: seconds per test (-m 'not slow' skips)

ROOT = Path(__file__).resolve().parents[1]
TUTORIALS = ROOT / "docs" / "tutorials"
PICTURE = re.compile(r"!\[[^\]]*\]\(img/([^)]+\.png)\)")


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


runner = _load("tutorial_runner", TUTORIALS / "run.py")
CHAPTERS = runner.chapters()


def test_there_are_six_chapters_with_code():
    assert [c.name[:2] for c in CHAPTERS] == ["01", "02", "03", "04", "05", "06"]
    for chapter in CHAPTERS:
        assert len(runner.python_blocks(chapter)) >= 3, chapter.name


FORK_CHAPTERS = """
import json, os, sys
from pathlib import Path

sys.path.insert(0, sys.argv[1])
import run as runner  # docs/tutorials/run.py
import matplotlib.figure, neatlite, qlearn, sim, study  # what the chapters import
from tests.forked import fork_call

sim.RaceEnv("map1_loop")  # the map most chapters drive: its tables, built once for all
base, status = Path(sys.argv[2]), {}


def chapter(name, folder, log):  # one chapter, as ``python run.py NN --img-dir img`` in folder
    fd = os.open(log, os.O_WRONLY | os.O_CREAT)
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.chdir(folder)
    return runner.main([name[:2], "--img-dir", str(folder / "img")])


for name in sys.argv[3:]:
    folder, log = base / name, base / f"{name}.log"
    folder.mkdir()
    pid = fork_call(lambda: chapter(name, folder, log))
    status[name] = os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])
print(json.dumps(status))
"""


@pytest.fixture(scope="module")
def chapter_runs(tmp_path_factory):
    """Every chapter, run once: ``{chapter stem: (exit code, its output, its working folder)}``,
    the folder holding ``img/``, where its pictures went. Shared by the tests of the chapters.

    One Python process imports the libraries and builds map1_loop's tables (most chapters
    drive it), then forks a child per chapter that runs ``run.py``'s ``main`` on it: each
    chapter still starts from a process that no other chapter touched, without paying about
    2.5 s of CPU for its own interpreter, imports and map1_loop."""
    base = tmp_path_factory.mktemp("chapters")
    env = dict(os.environ, SDL_VIDEODRIVER="dummy", MPLBACKEND="Agg", PYTHONPATH=str(ROOT))
    names = [c.stem for c in CHAPTERS]
    done = subprocess.run(
        [sys.executable, "-c", FORK_CHAPTERS, str(TUTORIALS), str(base), *names],
        cwd=base, env=env, capture_output=True, text=True, timeout=1800,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    status = json.loads(done.stdout.splitlines()[-1])
    return {
        name: (status[name], (base / f"{name}.log").read_text(encoding="utf-8"), base / name)
        for name in names
    }


@pytest.mark.parametrize("chapter", CHAPTERS, ids=[c.stem for c in CHAPTERS])
def test_chapter_runs_top_to_bottom_and_makes_its_pictures(chapter, chapter_runs):
    code, output, folder = chapter_runs[chapter.stem]
    img = folder / "img"
    assert code == 0, output[-6000:]
    shown = PICTURE.findall(chapter.read_text(encoding="utf-8"))
    assert shown, f"{chapter.name} shows no picture"
    for name in shown:
        assert (img / name).is_file(), f"{chapter.name} shows img/{name}; its code did not write it"
        assert (TUTORIALS / "img" / name).is_file(), f"img/{name} is not committed"
    assert list(folder.glob("*")) == [img], "a chapter left files in the working folder"


@pytest.mark.parametrize("chapter", CHAPTERS, ids=[c.stem for c in CHAPTERS])
def test_chapter_links_existing_functions(chapter):
    refs = paper_map.references(chapter.read_text(encoding="utf-8"))
    symbols = [(p, s) for p, s in refs if s]
    assert len(symbols) >= 3, f"{chapter.name} links fewer than 3 functions"
    problems = [
        f"`{p}::{s}`: {problem}"
        for p, s in refs
        if (problem := paper_map.reference_problem(ROOT, p, s)) is not None
    ]
    assert not problems, f"{chapter.name} has stale references:\n" + "\n".join(problems)


def test_runner_reports_the_markdown_line_of_a_failing_block(tmp_path, monkeypatch):
    page = tmp_path / "99-broken.md"
    page.write_text(
        "# t\n\n```python\nx = 1\n```\n\ntext\n\n```python\ny = x + 1\nraise ValueError(y)\n```\n",
        encoding="utf-8",
    )
    assert runner.python_blocks(page) == [(4, "x = 1\n"), (10, "y = x + 1\nraise ValueError(y)\n")]
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("TUTORIAL_IMG_DIR", "")  # restored after the test
    with pytest.raises(ValueError, match="2") as failure:
        runner.run_chapter(page, tmp_path / "img")
    last = failure.traceback[-1]
    assert Path(str(last.path)) == page and last.lineno + 1 == 11
    assert Path.cwd() == tmp_path  # the runner went back to the working folder


def test_the_docs_site_names_every_page_and_documents_importable_modules():
    """What ``mkdocs build --strict`` needs, checked without mkdocs: the nav's pages exist, each
    tutorial is in the nav, and every ``::: module`` of the API pages imports."""
    config = (ROOT / "mkdocs.yml").read_text(encoding="utf-8")
    pages = re.findall(r":\s*(\S+\.md)\s*$", config, re.M)
    assert all((ROOT / "docs" / page).is_file() for page in pages), pages
    for chapter in CHAPTERS:
        assert f"tutorials/{chapter.name}" in pages, f"{chapter.name} is not in the site's nav"
    assert "paper-map.md" in pages
    for package in ("sim", "neatlite", "qlearn", "study"):
        page = ROOT / "docs" / "api" / f"{package}.md"
        assert f"api/{package}.md" in pages
        modules = re.findall(r"^::: ([\w.]+)", page.read_text(encoding="utf-8"), re.M)
        assert modules[0] == package and len(modules) > 5, page
        for name in modules:
            importlib.import_module(name)
