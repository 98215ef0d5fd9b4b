"""``study neat`` through the real entry point: the run folder, reproducibility, resume."""

from pathlib import Path

import pytest

from neatlite.checkpoint import restore_checkpoint
from neatlite.config import Config
from neatlite.genome import Genome
from study.presets import NEAT_TEST_EPISODES
from tests.study.budgets import NEAT_ARGS

ROOT = Path(__file__).resolve().parents[2]

FIGURES = {
    "fitness_best.png", "fitness_best_mean.png", "fitness_mean.png",
    "species_fitness.png", "species_diversity.png", "best_network.png",
}  # fmt: skip
RECORD_KEYS = {
    "generation", "best_fitness", "mean_fitness", "stdev_fitness", "best_ever_fitness",
    "n_species", "species_sizes", "species_fitness", "env_steps", "max_laps", "first_lap_step",
    "best_distance", "steps", "seconds",
}  # fmt: skip


@pytest.fixture(scope="session")
def fitness_curve(read_json):
    """``fitness_curve(run)``: the (best, mean) fitness of each generation of a NEAT run."""

    def curve(run) -> list[tuple[float, float]]:
        return [(r["best_fitness"], r["mean_fitness"]) for r in read_json(run / "generations.json")]

    return curve


@pytest.fixture(scope="module")
def straight4(tmp_path_factory, run_cli):
    """An uninterrupted 4-generation run, seed 3."""
    out = tmp_path_factory.mktemp("neat4") / "run"
    assert run_cli(["neat", *NEAT_ARGS, "--generations", "4", "--seed", "3", "--out", out]) == 0
    return out


@pytest.mark.slow
def test_config_ini_is_the_config_used(neat_run):
    config = Config.from_file(neat_run / "config.ini")
    assert config.neat.pop_size == 10
    assert (config.genome.num_inputs, config.genome.num_outputs) == (5, 6)


@pytest.mark.slow
def test_one_generation_record_per_generation(neat_run, read_csv, read_json):
    records = read_json(neat_run / "generations.json")
    assert [r["generation"] for r in records] == [0, 1]
    for r in records:
        assert RECORD_KEYS <= set(r)
        assert sum(r["species_sizes"].values()) == 10
        assert r["n_species"] == len(r["species_sizes"])
        assert r["best_fitness"] == max(r["species_fitness"].values())
        assert 0 < r["env_steps"] <= 10 * 200
    rows = read_csv(neat_run / "generations.csv")
    assert [float(row["best_fitness"]) for row in rows] == [r["best_fitness"] for r in records]


def test_best_genome_loads_and_is_the_best_ever(neat_run, read_json):
    config = Config.from_file(neat_run / "config.ini")
    genome = Genome.load(neat_run / "best_genome.json", config)
    records = read_json(neat_run / "generations.json")
    assert genome.fitness == max(r["best_fitness"] for r in records)
    assert read_json(neat_run / "summary.json")["best_fitness"] == genome.fitness


def test_figures_are_pngs(neat_run):
    for name in FIGURES:
        assert (neat_run / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name


@pytest.mark.slow
def test_only_the_two_newest_checkpoints_are_kept(straight4):
    kept = sorted(p.name for p in straight4.glob("checkpoint-*"))
    assert kept == ["checkpoint-3", "checkpoint-4"]
    assert restore_checkpoint(straight4 / "checkpoint-4").generation == 4


@pytest.mark.slow
def test_same_seed_gives_the_same_fitness_curve(neat_run, tmp_path, run_cli, fitness_curve):
    out = tmp_path / "again"
    assert run_cli(["neat", *NEAT_ARGS, "--generations", "2", "--seed", "3", "--out", out]) == 0
    assert fitness_curve(out) == fitness_curve(neat_run)


@pytest.mark.slow
def test_bare_resume_continues_to_the_straight_runs_result(
    straight4, tmp_path, read_json, run_cli, fitness_curve
):
    """Resumed with only --generations: the run keeps its own settings (pop, steps, seed)."""
    out = tmp_path / "cut"
    assert run_cli(["neat", *NEAT_ARGS, "--generations", "2", "--seed", "3", "--out", out]) == 0
    assert run_cli(["neat", "--generations", "4", "--resume", out]) == 0
    assert [r["generation"] for r in read_json(out / "generations.json")] == [0, 1, 2, 3]
    assert fitness_curve(out) == fitness_curve(straight4)
    assert read_json(out / "best_genome.json") == read_json(straight4 / "best_genome.json")


def test_zero_generations_is_rejected(tmp_path, run_cli):
    out = tmp_path / "zero"
    assert run_cli(["neat", *NEAT_ARGS, "--generations", "0", "--out", out]) == 2


@pytest.mark.slow
def test_ctrl_c_mid_run_then_resume_ends_like_the_straight_run(
    straight4, tmp_path, monkeypatch, read_json, run_cli, fitness_curve
):
    import study.neat_fitness

    original = study.neat_fitness.NeatDriver.__call__

    def stop_in_third_generation(self, genomes, config):
        if len(self.generations) == 2:
            raise KeyboardInterrupt
        return original(self, genomes, config)

    monkeypatch.setattr(study.neat_fitness.NeatDriver, "__call__", stop_in_third_generation)
    out = tmp_path / "cut"
    assert run_cli(["neat", *NEAT_ARGS, "--generations", "4", "--seed", "3", "--out", out]) == 130
    assert [r["generation"] for r in read_json(out / "generations.json")] == [0, 1]
    assert sorted(p.name for p in out.glob("checkpoint-*")) == ["checkpoint-1", "checkpoint-2"]
    monkeypatch.undo()
    assert run_cli(["neat", "--resume", out]) == 0
    assert fitness_curve(out) == fitness_curve(straight4)
    assert read_json(out / "best_genome.json") == read_json(straight4 / "best_genome.json")


@pytest.mark.slow
def test_resumed_summary_counts_all_training_time(tmp_path, monkeypatch, read_json, run_cli):
    """On a clock that advances one second per generation's drive and stands still otherwise,
    three generations take three seconds, however many of them came before the resume."""
    import time

    import study.neat_fitness

    clock = [0.0]
    drive = study.neat_fitness.NeatDriver.drive

    def timed_drive(self, genomes, config):
        clock[0] += 1.0
        return drive(self, genomes, config)

    monkeypatch.setattr(time, "perf_counter", lambda: clock[0])
    monkeypatch.setattr(study.neat_fitness.NeatDriver, "drive", timed_drive)
    out = tmp_path / "cut"
    assert run_cli(["neat", *NEAT_ARGS, "--generations", "2", "--seed", "3", "--out", out]) == 0
    assert read_json(out / "summary.json")["train_seconds"] == 2.0
    assert run_cli(["neat", "--generations", "3", "--resume", out]) == 0
    assert [r["seconds"] for r in read_json(out / "generations.json")] == [1.0, 1.0, 1.0]
    assert read_json(out / "summary.json")["train_seconds"] == 3.0


@pytest.mark.slow
def test_ctrl_c_in_the_first_generation_then_resume_starts_over(
    neat_run, tmp_path, monkeypatch, run_cli, fitness_curve
):
    import study.neat_fitness

    def stop(self, genomes, config):
        raise KeyboardInterrupt

    monkeypatch.setattr(study.neat_fitness.NeatDriver, "__call__", stop)
    out = tmp_path / "cut"
    assert run_cli(["neat", *NEAT_ARGS, "--generations", "2", "--seed", "3", "--out", out]) == 130
    assert not list(out.glob("checkpoint-*"))
    monkeypatch.undo()
    assert run_cli(["neat", "--resume", out]) == 0
    assert fitness_curve(out) == fitness_curve(neat_run)


def test_best_genome_drives_the_test_episodes(neat_run, read_csv, read_json):
    rows = read_csv(neat_run / "test.csv")
    assert len(rows) == NEAT_TEST_EPISODES == 10  # the default
    assert all(1 <= int(r["steps"]) <= 200 for r in rows)
    summary = read_json(neat_run / "summary.json")
    mean_laps = sum(int(r["laps"]) for r in rows) / len(rows)
    assert summary["test_mean_laps"] == pytest.approx(mean_laps)
    crashes = sum(r["crashed"] == "True" for r in rows) / len(rows)
    assert summary["test_crash_rate"] == pytest.approx(crashes)


@pytest.mark.slow
def test_reaching_the_fitness_threshold_ends_the_run_like_neat_python(tmp_path, read_json):
    """neat-python's usual setting (no_fitness_termination = False) with a threshold the first
    generation reaches: the run ends after that generation, saying why, instead of evaluating
    generation 0 forever."""
    import subprocess
    import sys

    text = (ROOT / "study" / "presets" / "neat_quick.ini").read_text()
    text = text.replace("fitness_threshold     = 100000000", "fitness_threshold     = 0.0001")
    text = text.replace("no_fitness_termination = True", "no_fitness_termination = False")
    ini = tmp_path / "threshold.ini"
    ini.write_text(text)
    out = tmp_path / "run"
    argv = [
        sys.executable,
        "-m",
        "study.cli",
        "neat",
        "--config",
        str(ini),
        "--generations",
        "5",
        "--pop",
        "10",
        "--max-steps",
        "60",
        "--test-episodes",
        "0",
        "--no-figures",
        "--out",
        str(out),
    ]
    done = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stderr[-2000:]
    summary = read_json(out / "summary.json")
    assert summary["stop_reason"] == "fitness_threshold"
    assert summary["generations"] == 1
    assert len(read_json(out / "generations.json")) == 1


def test_table2_is_one_setting_in_two_forms():
    """Table II is written twice, as ``neatlite.presets.study_table2`` (for library users) and
    as ``study/presets/neat_paper.ini`` (the file ``study neat --preset paper`` reads): they
    must be the same configuration, field for field."""
    from neatlite import Config
    from neatlite.presets import study_table2
    from study.presets import preset_config_path

    assert Config.from_file(preset_config_path("paper")) == study_table2()


def test_the_neat_preset_config_applies_only_the_overrides_given(tmp_path):
    """``study.presets.preset_neat_config`` is the one place a NEAT config is made from a
    preset: the preset's INI file (or the ``--config`` one), with the overrides that are set;
    an override left at None keeps the file's value, as ``preset_qconfig`` does."""
    from study.presets import preset_config_path, preset_neat_config

    quick = Config.from_file(preset_config_path("quick"))
    assert preset_neat_config("quick") == quick
    assert preset_neat_config("quick", neat={"pop_size": None}) == quick
    bigger = preset_neat_config("quick", neat={"pop_size": 7}, genome={"conn_add_prob": 0.25})
    assert bigger == quick.replace(neat={"pop_size": 7}, genome={"conn_add_prob": 0.25})
    ini = tmp_path / "mine.ini"
    ini.write_text(preset_config_path("paper").read_text(encoding="utf-8"), encoding="utf-8")
    assert preset_neat_config("quick", ini) == Config.from_file(preset_config_path("paper"))
    with pytest.raises(ValueError, match="unknown NEAT preset"):
        preset_neat_config("huge")


def test_a_resumed_run_rewrites_a_champions_file_torn_by_a_kill(tmp_path):
    """A kill inside the append leaves half a line; the resumed run (its champions restored
    from the checkpoint) must not append after it, which would glue two records together."""
    import json

    from study.neat_run import GenerationRecorder, _read_champions

    first, second, third = ({"key": k, "nodes": [], "connections": []} for k in (1, 2, 3))
    path = tmp_path / "champions.jsonl"
    path.write_text(json.dumps(first) + "\n" + json.dumps(second)[:10])  # torn second line
    recorder = GenerationRecorder(tmp_path, driver=None, records=[], champions=[first, second])
    recorder._append_champions()
    recorder.champions.append(third)
    recorder._append_champions()
    assert _read_champions(tmp_path) == [first, second, third]
    assert len(path.read_text().splitlines()) == 3


@pytest.mark.slow
def test_resume_names_a_record_that_lacks_a_key(tmp_path, capsys, read_json, run_cli):
    """A hand-edited ``generations.json`` whose record lost a key is an error that names the
    file, the record and the key, not a bare KeyError; the run folder is left as it was."""
    import json

    out = tmp_path / "cut"
    assert run_cli(["neat", *NEAT_ARGS, "--generations", "2", "--seed", "3", "--out", out]) == 0
    records = read_json(out / "generations.json")
    del records[1]["species_fitness"]
    (out / "generations.json").write_text(json.dumps(records))
    before = (out / "generations.json").read_bytes()
    capsys.readouterr()
    assert run_cli(["neat", "--generations", "3", "--resume", out]) == 2
    err = capsys.readouterr().err
    assert "generations.json" in err and "record 1" in err and "species_fitness" in err
    assert (out / "generations.json").read_bytes() == before
