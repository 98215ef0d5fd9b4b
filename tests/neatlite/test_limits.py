"""Size limits: a clear error before anything large is built or read, and each can be raised."""

import gzip
import json

import pytest

from neatlite import limits
from neatlite.checkpoint import restore_checkpoint, save_checkpoint
from neatlite.config import Config, GenomeSection, NeatSection
from neatlite.errors import CheckpointError, ConfigError, GenomeFileError
from neatlite.genome import Genome
from neatlite.population import Population


def test_the_documented_defaults():
    assert limits.MAX_POP_SIZE == 100_000
    assert (limits.MAX_NODES, limits.MAX_CONNECTIONS) == (100_000, 1_000_000)
    assert limits.MAX_CONFIG_FILE_BYTES == 1 << 20
    assert limits.MAX_GENOME_FILE_BYTES == limits.MAX_CHECKPOINT_FILE_BYTES == 64 << 20
    assert limits.MAX_CHECKPOINT_JSON_BYTES == 256 << 20


def test_pop_size_is_limited_and_the_limit_can_be_raised(monkeypatch):
    with pytest.raises(ConfigError) as info:
        Config.from_string(Config().to_ini().replace("= 150", "= 10000000000"), "huge.ini")
    err = info.value
    assert (err.section, err.key, err.value) == ("NEAT", "pop_size", 10_000_000_000)
    assert "huge.ini" in str(err) and "neatlite.limits.MAX_POP_SIZE" in str(err)
    assert NeatSection(pop_size=100_000).pop_size == 100_000
    monkeypatch.setattr(limits, "MAX_POP_SIZE", 200_000)
    assert NeatSection(pop_size=200_000).pop_size == 200_000


def test_network_size_is_limited_before_a_genome_is_built(monkeypatch):
    with pytest.raises(ConfigError, match="nodes per genome .* 200,001 .*MAX_NODES") as info:
        GenomeSection(num_inputs=200_000)
    assert info.value.key == "num_inputs"
    with pytest.raises(ConfigError, match="initial connections .* 2,000,000 .*MAX_CONNECTIONS"):
        GenomeSection(num_inputs=2000, num_outputs=1000)
    # partial modes build the whole candidate list first, so it counts whole
    with pytest.raises(ConfigError, match="MAX_CONNECTIONS"):
        GenomeSection(num_inputs=2000, num_outputs=1000, initial_connection="partial 0.01")
    assert GenomeSection(num_inputs=2000, num_outputs=1000, initial_connection="unconnected")
    monkeypatch.setattr(limits, "MAX_CONNECTIONS", 3_000_000)
    assert GenomeSection(num_inputs=2000, num_outputs=1000).num_inputs == 2000


def _checkpoint(tmp_path):
    population = Population(Config(neat=NeatSection(pop_size=10)), seed=0)
    path = tmp_path / "checkpoint"
    save_checkpoint(population, path)
    return path


@pytest.mark.slow
def test_a_gzip_bomb_is_stopped_while_unzipping(tmp_path, monkeypatch):
    monkeypatch.setattr(limits, "MAX_CHECKPOINT_JSON_BYTES", 1 << 20)
    bomb = tmp_path / "bomb"
    bomb.write_bytes(gzip.compress(b"[" + b" " * (50 << 20) + b"]"))  # 50 MiB from 50 kB
    assert bomb.stat().st_size < 100_000
    with pytest.raises(CheckpointError) as info:
        restore_checkpoint(bomb)
    text = str(info.value)
    assert text.startswith(f"{bomb}: unzipped size ") and "MAX_CHECKPOINT_JSON_BYTES" in text
    assert "at least" in text  # it stopped early, it did not unpack the 50 MiB
    assert restore_checkpoint(_checkpoint(tmp_path)).generation == 0  # a real one still loads


def test_checkpoint_file_size_and_population_are_limited(tmp_path, monkeypatch):
    path = _checkpoint(tmp_path)
    monkeypatch.setattr(limits, "MAX_CHECKPOINT_FILE_BYTES", 100)
    with pytest.raises(CheckpointError, match=f"{path}: file size in bytes .* 100 "):
        restore_checkpoint(path)
    monkeypatch.setattr(limits, "MAX_CHECKPOINT_FILE_BYTES", 64 << 20)
    monkeypatch.setattr(limits, "MAX_POP_SIZE", 5)
    with pytest.raises(CheckpointError, match=f"{path}: .*pop_size = 10: .*MAX_POP_SIZE"):
        restore_checkpoint(path)  # its config's pop_size
    small = Config(neat=NeatSection(pop_size=5))
    with pytest.raises(CheckpointError, match=f"{path}: .*genomes in population 10 .*MAX_POP"):
        restore_checkpoint(path, small)  # its list of genomes


def test_genome_files_are_limited(tmp_path, monkeypatch):
    genome = Population(Config(neat=NeatSection(pop_size=2)), seed=0).population[1]
    path = tmp_path / "genome.json"
    genome.save(path)
    monkeypatch.setattr(limits, "MAX_GENOME_FILE_BYTES", 50)
    with pytest.raises(GenomeFileError, match=f"{path}: file size in bytes .*GENOME_FILE"):
        Genome.load(path)
    monkeypatch.setattr(limits, "MAX_GENOME_FILE_BYTES", 64 << 20)
    data = genome.to_dict()
    data["connections"] = data["connections"] * 3
    path.write_text(json.dumps(data))
    monkeypatch.setattr(limits, "MAX_CONNECTIONS", 5)
    with pytest.raises(GenomeFileError, match=f"{path}: connections in the genome 6 .*"):
        Genome.load(path)


def test_config_files_are_limited(tmp_path):
    path = tmp_path / "long.ini"
    path.write_text(Config().to_ini() + "#" * (1 << 20))
    with pytest.raises(ConfigError) as info:
        Config.from_file(path)
    assert info.value.filename == str(path) and "MAX_CONFIG_FILE_BYTES" in str(info.value)
