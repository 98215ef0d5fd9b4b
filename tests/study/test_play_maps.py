"""``study play --record`` with both kinds of agent, ``study maps`` and its preview sheet, and
the console script run as a real subprocess."""

import json
import os
import re
import shutil
import subprocess
import sys
from importlib import metadata

import pytest
from PIL import Image

import sim
from sim.track import ASPECT_KEYS
from study.agents import load_agent
from study.evaluate import run_episodes

STEPS = 20


def drive_line(out: str) -> tuple[str, int, int]:
    m = re.search(r"(\w+) agent on (\w+): (\d+) steps .*?, (\d+) laps", out)
    assert m, out
    return m.group(1), int(m.group(3)), int(m.group(4))


@pytest.mark.parametrize(
    ("agent", "kind"),
    [("q_dir", "qlearn"), ("q_npz", "qlearn"), ("neat_json", "neat"), ("neat_dir", "neat")],
)
@pytest.mark.slow
def test_play_records_a_gif_of_the_agents_own_drive(
    agent, kind, q_run, neat_run, tmp_path, capsys, run_cli
):
    path = {
        "q_dir": q_run,
        "q_npz": q_run / "qtable.npz",
        "neat_json": neat_run / "best_genome.json",
        "neat_dir": neat_run,
    }[agent]
    gif = tmp_path / "x.gif"
    code = run_cli(["play", "--agent", path, "--map", "map1_loop", "--record", gif,
                    "--max-steps", STEPS])  # fmt: skip
    assert code == 0
    got_kind, steps, laps = drive_line(capsys.readouterr().out)
    assert got_kind == kind
    # the same agent on the same start pose, driven by the test harness: the same drive
    expected = run_episodes(load_agent(path), sim.load_track("map1_loop"), 1, limit=STEPS)[0]
    assert (steps, laps) == (expected.steps, expected.laps)
    with Image.open(gif) as im:
        assert im.format == "GIF"
        assert im.n_frames == 1 + steps // 4
        assert im.size[0] > 0 and im.size[1] > 0


@pytest.mark.slow
def test_neat_genome_copied_without_its_config_still_plays(neat_run, tmp_path, run_cli):
    """Away from its run folder a genome uses the paper preset's config (same 5 in, 6 out)."""
    lone = tmp_path / "best.json"
    shutil.copy(neat_run / "best_genome.json", lone)
    assert run_cli(["play", "--agent", lone, "--record", tmp_path / "x.gif", "--max-steps", 8]) == 0


@pytest.mark.slow
def test_maps_lists_all_six_with_their_aspects(capsys, run_cli):
    assert run_cli(["maps"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["map", *ASPECT_KEYS]
    rows = {line.split()[0]: line.split()[1:] for line in lines[1:]}
    assert sorted(rows) == sorted(sim.list_tracks())
    assert len(rows) == 6
    for name, values in rows.items():
        aspects = sim.load_track(name).aspects
        assert values == [str(aspects[k]) for k in ASPECT_KEYS]


@pytest.mark.slow
def test_maps_preview_writes_a_png(tmp_path, run_cli):
    sheet = tmp_path / "sheet" / "maps.png"
    assert run_cli(["maps", "--preview", sheet]) == 0
    with Image.open(sheet) as im:
        assert im.format == "PNG"
        assert im.size[0] > 500 and im.size[1] > 300


def _subprocess(argv: list, cwd) -> subprocess.CompletedProcess:
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "MPLBACKEND": "Agg"}
    return subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=120)


@pytest.mark.slow
def test_python_m_study_cli_runs_qlearn_in_a_subprocess(tmp_path):
    """... and a run that draws no figures never imports matplotlib (``-X importtime`` lists
    every module the process imported on stderr): not for its figures, nor for the version
    that ``run.json`` records."""
    argv = [sys.executable, "-X", "importtime", "-m", "study.cli", "qlearn", "--episodes", "5",
            "--max-steps", "50", "--test-episodes", "1", "--no-figures", "--out", "q"]  # fmt: skip
    done = _subprocess(argv, tmp_path)
    assert done.returncode == 0, done.stderr
    assert (tmp_path / "q" / "summary.json").is_file()
    assert "results in q" in done.stdout
    imported = {line.split("|")[-1].strip() for line in done.stderr.splitlines() if "|" in line}
    assert {"study.q_run", "numpy", "pygame"} <= imported  # the listing is there
    assert not {m for m in imported if m.split(".")[0] == "matplotlib"}
    info = json.loads((tmp_path / "q" / "run.json").read_text())
    assert info["versions"]["matplotlib"] == metadata.version("matplotlib")


@pytest.mark.skipif(
    shutil.which("study") is None, reason="the study console script is not installed"
)
@pytest.mark.slow
def test_console_script_fails_cleanly_on_a_bad_map(tmp_path):
    bad = _subprocess(["study", "neat", "--map", "nowhere", "--out", "n"], tmp_path)
    assert bad.returncode == 2
    assert "map1_loop" in bad.stderr and "Traceback" not in bad.stderr
    assert not (tmp_path / "n").exists()
