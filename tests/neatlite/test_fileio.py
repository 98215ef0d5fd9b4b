"""Every file neatlite writes is atomic and gets the mode a plain open() would give it."""

import os
import stat

import pytest

from neatlite import fileio
from neatlite.checkpoint import Checkpointer, save_checkpoint
from neatlite.config import Config, NeatSection
from neatlite.population import Population
from neatlite.reporting import StatisticsReporter


@pytest.fixture
def umask():
    """Set the process umask for one test, then put the old one back."""
    old = os.umask(0o022)
    yield lambda mask: os.umask(mask)
    os.umask(old)


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


@pytest.fixture
def write_everything(xor_eval_genomes):
    """``write_everything(folder)``: run a tiny population and save every kind of file neatlite
    writes into ``folder``; returns their paths, sorted."""

    def write(folder) -> list:
        pytest.importorskip("matplotlib")
        from neatlite import visualize

        config = Config(neat=NeatSection(pop_size=10))
        population = Population(config, seed=0)
        stats = StatisticsReporter()
        population.add_reporter(stats)
        checkpointer = Checkpointer(1, filename_prefix=str(folder / "ck-"))
        population.add_reporter(checkpointer)
        best = population.run(xor_eval_genomes, 2)
        config.save(folder / "config.ini")
        best.save(folder / "best_genome.json")
        save_checkpoint(population, folder / "checkpoint")
        stats.save_json(folder / "stats.json")
        stats.save(prefix=str(folder / "stats-"))
        visualize.draw_net(config, best, folder / "net.png")
        visualize.plot_stats(stats, folder / "fitness.png")
        visualize.plot_species(stats, folder / "species.png")
        return sorted(folder.iterdir())

    return write


@pytest.mark.slow
def test_every_writer_gives_0644_under_umask_022(tmp_path, umask, write_everything):
    umask(0o022)
    written = write_everything(tmp_path)
    assert [p.name for p in written] == [
        "best_genome.json", "checkpoint", "ck-1", "ck-2", "config.ini", "fitness.png", "net.png",
        "species.png", "stats-fitness_history.csv", "stats-speciation.csv",
        "stats-species_fitness.csv", "stats.json",
    ]  # fmt: skip
    assert {p.name: oct(_mode(p)) for p in written} == {p.name: "0o644" for p in written}


def test_the_umask_is_respected_like_a_plain_open(tmp_path, umask):
    umask(0o077)
    fileio.atomic_write_text(tmp_path / "private.txt", "x")
    with open(tmp_path / "plain.txt", "w") as fh:
        fh.write("x")
    assert _mode(tmp_path / "private.txt") == _mode(tmp_path / "plain.txt") == 0o600
    umask(0o002)
    fileio.atomic_write_bytes(tmp_path / "group.bin", b"x")
    assert _mode(tmp_path / "group.bin") == 0o664


def test_replace_keeps_no_temporary_and_a_failed_write_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "data.txt"
    fileio.atomic_write_text(target, "old")
    fileio.atomic_write_text(target, "new")
    assert target.read_text() == "new" and os.listdir(tmp_path) == ["data.txt"]

    def disk_full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", disk_full)
    with pytest.raises(OSError, match="No space"):
        fileio.atomic_write_text(target, "newer")
    assert target.read_text() == "new" and os.listdir(tmp_path) == ["data.txt"]
