"""Bad input through ``study.cli.main``: exit code 2, a message that says what is wrong and
what would be right, and nothing created or overwritten."""

import re

import numpy as np
import pytest

import sim
from neatlite.config import Config
from neatlite.population import Population
from qlearn import QLearner
from tests.study.budgets import NEAT_ARGS, Q_ARGS

MAPS_DIR = sim.load_track("map1_loop").image_path.parent


def error_of(capsys) -> str:
    return capsys.readouterr().err


@pytest.mark.parametrize(
    "argv",
    [
        ["qlearn", *Q_ARGS],
        ["neat", *NEAT_ARGS, "--generations", "1"],
        ["compare", "--seeds", "1", "--budget", "100"],
    ],
    ids=["qlearn", "neat", "compare"],
)
def test_unknown_map_lists_the_bundled_ones_and_creates_nothing(argv, tmp_path, capsys, run_cli):
    out = tmp_path / "out"
    flag = "--maps" if argv[0] == "compare" else "--map"
    assert run_cli([*argv, flag, "map9_nowhere", "--out", out]) == 2
    err = error_of(capsys)
    assert "map9_nowhere" in err
    assert all(name in err for name in sim.list_tracks())
    assert not out.exists()


def test_play_with_unknown_map_lists_the_bundled_ones(q_run, tmp_path, capsys, run_cli):
    argv = ["play", "--agent", q_run, "--map", "nowhere", "--record", tmp_path / "x.gif"]
    assert run_cli(argv) == 2
    assert "map6_long" in error_of(capsys)
    assert not (tmp_path / "x.gif").exists()


@pytest.mark.parametrize(
    "argv",
    [["qlearn", *Q_ARGS], ["neat", *NEAT_ARGS, "--generations", "1"],
     ["compare", "--maps", "map1_loop", "--seeds", "1", "--budget", "100"]],
    ids=["qlearn", "neat", "compare"],
)  # fmt: skip
def test_existing_non_empty_out_is_never_overwritten(argv, tmp_path, capsys, folder_state, run_cli):
    out = tmp_path / "taken"
    out.mkdir()
    (out / "run.json").write_text('{"mine": true}')
    (out / "notes.txt").write_text("keep me")
    before = folder_state(out)
    assert run_cli([*argv, "--out", out]) == 2
    err = error_of(capsys)
    assert str(out) in err and "--resume" in err
    assert folder_state(out) == before
    assert (out / "notes.txt").read_text() == "keep me"


@pytest.mark.slow
def test_existing_empty_out_is_used(tmp_path, run_cli):
    out = tmp_path / "empty"
    out.mkdir()
    assert run_cli(["qlearn", *Q_ARGS, "--out", out]) == 0
    assert (out / "summary.json").is_file()


@pytest.mark.parametrize("command", ["qlearn", "neat", "compare"])
@pytest.mark.parametrize("folder", ["empty", "missing", "other"])
def test_resume_needs_a_run_folder(command, folder, tmp_path, capsys, folder_state, run_cli):
    target = tmp_path / "f"
    if folder != "missing":
        target.mkdir()
    if folder == "other":
        (target / "data.csv").write_text("a,b\n")
    before = folder_state(tmp_path)
    argv = [command, "--resume", target]
    if command == "compare":
        argv += ["--maps", "map1_loop"]
    assert run_cli(argv) == 2
    assert "run.json" in error_of(capsys)
    assert folder_state(tmp_path) == before


def _xor_genome(path):
    config = Config.from_file(MAPS_DIR.parent / "examples" / "xor_config.ini")
    next(iter(Population(config, seed=0).population.values())).save(path)


def _small_table(path):
    QLearner((3, 3), 2, alpha=0.5, gamma=0.9, epsilon=0.1, seed=0).save(path)


BAD_AGENTS = {
    "garbage.npz": lambda p: p.write_bytes(np.random.default_rng(0).bytes(400)),
    "garbage.json": lambda p: p.write_text("{not json"),
    "empty.json": lambda p: p.write_text(""),
    "track.json": lambda p: p.write_text((MAPS_DIR / "map1_loop.json").read_text()),
    "list.json": lambda p: p.write_text("[1, 2, 3]"),
    "arrays.npz": lambda p: np.savez(p, x=np.zeros(3)),
    "agent.pkl": lambda p: p.write_bytes(b"\x80\x04K\x01."),
    "agent": lambda p: p.write_text("no suffix"),
}


@pytest.mark.parametrize("name", sorted(BAD_AGENTS))
def test_corrupt_or_foreign_agent_file_is_exit_2_naming_the_file(name, tmp_path, capsys, run_cli):
    path = tmp_path / name
    BAD_AGENTS[name](path)
    gif = tmp_path / "x.gif"
    assert run_cli(["play", "--agent", path, "--record", gif, "--max-steps", 5]) == 2
    err = error_of(capsys)
    assert str(path) in err and "Traceback" not in err
    if name in ("agent.pkl", "agent"):
        assert ".json" in err and ".npz" in err  # says which kinds would be right
    assert not gif.exists()


def test_missing_agent_file_and_agentless_folder(tmp_path, capsys, run_cli):
    assert run_cli(["play", "--agent", tmp_path / "nope.npz"]) == 2
    assert "does not exist" in error_of(capsys)
    assert run_cli(["play", "--agent", tmp_path]) == 2
    err = error_of(capsys)
    assert "best_genome.json" in err and "qtable.npz" in err


@pytest.mark.parametrize("name", ["small.npz", "xor.json"])
def test_agent_of_the_wrong_shape_is_named_at_load(name, tmp_path, capsys, run_cli):
    path = tmp_path / name
    (_small_table if name.endswith(".npz") else _xor_genome)(path)
    assert run_cli(["play", "--agent", path, "--record", tmp_path / "x.gif"]) == 2
    assert str(path) in error_of(capsys)


@pytest.mark.parametrize(
    "argv",
    [
        ["qlearn", "--preset", "huge"],
        ["neat", "--preset", "Paper"],
        ["compare", "--preset", "fast"],
    ],
)
def test_unknown_preset_is_rejected_by_argparse(argv, tmp_path, capsys, run_cli):
    assert run_cli([*argv, "--out", tmp_path / "o"]) == 2
    err = error_of(capsys)
    assert "invalid choice" in err and "paper" in err and "quick" in err
    assert not (tmp_path / "o").exists()


def test_zero_population_is_rejected_by_argparse(tmp_path, capsys, run_cli):
    out = tmp_path / "n"
    assert run_cli(["neat", "--pop", "0", "--generations", "1", "--out", out]) == 2
    assert "pop" in error_of(capsys)
    assert not out.exists()


def _ini_with(tmp_path, key: str, value: str):
    """The quick preset with one key changed."""
    from study.presets import preset_config_path

    text = preset_config_path("quick").read_text(encoding="utf-8")
    path = tmp_path / f"{key}.ini"
    path.write_text(re.sub(rf"(?m)^{key}\s*=.*$", f"{key} = {value}", text), encoding="utf-8")
    return path


@pytest.mark.parametrize(("key", "value"), [("num_inputs", "4"), ("num_outputs", "3")])
@pytest.mark.slow
def test_config_that_does_not_fit_the_car_is_rejected(key, value, tmp_path, capsys, run_cli):
    ini = _ini_with(tmp_path, key, value)
    out = tmp_path / "n"
    argv = ["neat", *NEAT_ARGS, "--generations", "1", "--config", ini, "--out", out]
    assert run_cli(argv) == 2
    err = error_of(capsys)
    assert key in err and str(ini) in err
    assert not out.exists()


@pytest.fixture
def bad_ini(tmp_path):
    """The quick preset with ``pop_size = 0``."""
    return _ini_with(tmp_path, "pop_size", "0")


@pytest.mark.parametrize("bad", ["config", "fitness"])
def test_rejected_neat_settings_leave_no_run_folder(bad, bad_ini, tmp_path, capsys, run_cli):
    out = tmp_path / "n"
    extra = ["--config", bad_ini] if bad == "config" else ["--fitness", "speed"]
    assert run_cli(["neat", *NEAT_ARGS, "--generations", "1", *extra, "--out", out]) == 2
    err = error_of(capsys)
    assert ("pop_size" in err) if bad == "config" else ("speed" in err and "study" in err)
    assert not out.exists() or not any(out.iterdir())


class Reached(Exception):
    """Raised by a guarded trainer: the command got as far as training."""


def _guard(monkeypatch, module: str, name: str) -> None:
    def refuse(*args, **kwargs):
        raise Reached(name)

    monkeypatch.setattr(f"{module}.{name}", refuse)


@pytest.mark.parametrize(
    ("command", "fixture", "trainer"),
    [("neat", "q_run", ("study.neat_run", "run_neat")),
     ("qlearn", "neat_run", ("study.q_run", "run_qlearning"))],
)  # fmt: skip
@pytest.mark.slow
def test_resume_refuses_a_run_of_another_command(
    command, fixture, trainer, request, tmp_path, monkeypatch, capsys, folder_state, run_cli
):
    import shutil

    other = tmp_path / "other"
    shutil.copytree(request.getfixturevalue(fixture), other)
    before = folder_state(other)
    _guard(monkeypatch, *trainer)
    assert run_cli([command, "--resume", other]) == 2
    assert "qlearn" in error_of(capsys)
    assert folder_state(other) == before
