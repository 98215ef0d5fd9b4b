"""Run-folder names stay inside their parent, stray or torn files are named errors, and
``study play`` without a display says so (issue 11, items 8, 9 and 11)."""

import shutil
from pathlib import Path

import pytest

from study.neat_run import checkpoints
from study.runs import default_run_dir, job_dir, safe_name

MAP_JSON = Path(__file__).resolve().parents[2] / "maps" / "map1_loop.json"


@pytest.mark.parametrize("name", ["x/../../escaped", "../up", "/abs/path", "a\\\\b", "..", ""])
def test_default_run_folder_stays_under_runs(name):
    folder = default_run_dir("qlearn", name, 0)
    assert folder.parent == Path("runs") and len(folder.parts) == 2
    assert not folder.name.startswith(".")


def test_a_track_given_by_path_names_its_compare_folder_by_its_stem(tmp_path):
    folder = job_dir(tmp_path, "qlearn", str(MAP_JSON), 0)
    assert folder == tmp_path / "runs" / "qlearn-map1_loop-s0"
    assert safe_name("map2_curves") == "map2_curves"  # bundled names are kept as they are


def test_stray_checkpoint_like_files_are_ignored(tmp_path):
    for name in [
        "checkpoint-3",
        "checkpoint-20.bak",
        "checkpoint-12",
        "checkpoint-",
        "checkpoint-x",
    ]:
        (tmp_path / name).write_text("")
    assert [p.name for p in checkpoints(tmp_path)] == ["checkpoint-3", "checkpoint-12"]


@pytest.mark.parametrize("content", ['[{"generation": 0', "{}", "[1, 2]"])
def test_a_torn_generations_json_on_resume_is_named(content, neat_run, tmp_path, capsys, run_cli):
    folder = tmp_path / "run"
    shutil.copytree(neat_run, folder)
    (folder / "generations.json").write_text(content)
    assert run_cli(["neat", "--resume", folder, "--generations", "3"]) == 2
    assert str(folder / "generations.json") in capsys.readouterr().err


def test_play_without_a_display_says_so_and_suggests_record(q_run, monkeypatch, capsys, run_cli):
    import pygame

    monkeypatch.delenv("SDL_VIDEODRIVER", raising=False)
    monkeypatch.setattr(pygame.display, "get_driver", lambda: "offscreen")
    assert run_cli(["play", "--agent", q_run, "--max-steps", "5"]) == 2
    err = capsys.readouterr().err
    assert "no display" in err and "--record" in err


@pytest.mark.parametrize("content", ["{", '{"seconds": 3}', "[1, -2]", '["3"]', "[true]"])
def test_a_malformed_wall_time_file_is_named(content, tmp_path):
    from study.runs import RunFolderError, read_wall_times

    (tmp_path / "wall_time.json").write_text(content)
    with pytest.raises(RunFolderError, match="wall_time.json"):
        read_wall_times(tmp_path)


def test_the_study_clock_adds_this_invocation_to_the_recorded_ones(tmp_path):
    from study.runs import StudyClock, read_wall_times

    assert read_wall_times(tmp_path) == []
    (tmp_path / "wall_time.json").write_text("[12.5, 30]")
    clock = StudyClock(tmp_path)
    clock.save()
    times = read_wall_times(tmp_path)
    assert times[:2] == [12.5, 30.0] and len(times) == 3 and clock.invocations == 3
    assert clock.total >= 42.5 + times[2]


def test_an_out_folder_that_is_a_symlink_loop_is_refused_by_name(tmp_path, capsys, run_cli):
    loop = tmp_path / "loop"
    loop.symlink_to(loop)
    argv = ["qlearn", "--map", "map1_loop", "--episodes", "1", "--out", loop]
    assert run_cli(argv) == 2
    assert f"output folder {loop} is a symbolic link that leads nowhere" in capsys.readouterr().err
