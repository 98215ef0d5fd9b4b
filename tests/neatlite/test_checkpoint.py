"""Checkpoints: a resumed run ends exactly where the uninterrupted one does."""

import gzip
import json
import pickle

import pytest
from core_helpers import xor_eval_genomes

from neatlite.checkpoint import Checkpointer, restore_checkpoint, save_checkpoint
from neatlite.config import Config, GenomeSection, NeatSection, SpeciesSetSection
from neatlite.errors import CheckpointError
from neatlite.population import Population
from neatlite.reporting import StatisticsReporter


def _config():
    return Config(
        neat=NeatSection(pop_size=40, fitness_threshold=1e9),
        genome=GenomeSection(num_inputs=2, num_outputs=1, node_add_prob=0.3),
        species_set=SpeciesSetSection(compatibility_threshold=2.0, target_num_species=3),
    )


def _state(pop):
    species = {sid: (sorted(s.members), s.representative.to_dict(), s.fitness_history,
                     s.last_improved) for sid, s in pop.species.species.items()}  # fmt: skip
    return (
        [g.to_dict() for g in pop.population.values()],
        species,
        pop.species.threshold,
        pop.rng.bit_generator.state,
        pop.innovation_tracker.to_dict(),
        pop.best_genome.to_dict(),
        pop.generation,
    )


def test_resumed_run_ends_where_the_uninterrupted_run_ends(tmp_path):
    straight = Population(_config(), seed=8)
    straight.run(xor_eval_genomes, 12)

    first = Population(_config(), seed=8)
    checkpointer = Checkpointer(5, filename_prefix=str(tmp_path / "ck-"))
    first.add_reporter(checkpointer)
    first.run(xor_eval_genomes, 7)
    assert checkpointer.saved == [str(tmp_path / "ck-5")]

    resumed = restore_checkpoint(tmp_path / "ck-5")
    assert resumed.generation == 5
    resumed.run(xor_eval_genomes, 7)
    assert _state(resumed) == _state(straight)


def test_manual_save_at_any_point_resumes_exactly(tmp_path):
    a = Population(_config(), seed=2)
    a.run(xor_eval_genomes, 3)
    save_checkpoint(a, tmp_path / "now")
    b = restore_checkpoint(tmp_path / "now")
    assert _state(a) == _state(b)
    a.run(xor_eval_genomes, 4)
    b.run(xor_eval_genomes, 4)
    assert _state(a) == _state(b)


def test_reporters_are_not_saved_and_config_can_be_replaced(tmp_path):
    pop = Population(_config(), seed=1)
    pop.add_reporter(StatisticsReporter())
    pop.run(xor_eval_genomes, 1)
    save_checkpoint(pop, tmp_path / "c")
    restored = restore_checkpoint(tmp_path / "c")
    assert restored.reporters.reporters == []
    assert restored.config == pop.config
    other = _config().replace(neat={"pop_size": 41})
    assert restore_checkpoint(tmp_path / "c", other).config.pop_size == 41
    text = gzip.decompress((tmp_path / "c").read_bytes()).decode()
    assert "StatisticsReporter" not in text and json.loads(text)["format"] == "neatlite-checkpoint"


def test_corrupt_or_foreign_files_raise_checkpoint_error(tmp_path):
    pop = Population(_config(), seed=1)
    save_checkpoint(pop, tmp_path / "good")
    raw = (tmp_path / "good").read_bytes()
    cases = {
        "truncated": raw[: len(raw) // 2],
        "pickle": pickle.dumps({"a": 1}),
        "json": gzip.compress(b'{"format": "something-else"}'),
        "garbage": gzip.compress(b"\xff\xfe not json"),
        "version": gzip.compress(
            json.dumps({"format": "neatlite-checkpoint", "version": 99}).encode()
        ),  # fmt: skip
        "fields": gzip.compress(
            json.dumps({"format": "neatlite-checkpoint", "version": 1}).encode()
        ),  # fmt: skip
    }
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
        with pytest.raises(CheckpointError, match=str(tmp_path / name)):  # names the file
            restore_checkpoint(tmp_path / name)
    with pytest.raises(CheckpointError, match="cannot read"):
        restore_checkpoint(tmp_path / "absent")


def test_checkpointer_needs_add_reporter():
    with pytest.raises(CheckpointError, match="add_reporter"):
        Checkpointer(1).end_generation(None, {}, None)


def test_time_interval_saves_every_generation_when_zero(tmp_path):
    pop = Population(_config(), seed=0)
    checkpointer = Checkpointer(None, time_interval_seconds=0.0,
                                filename_prefix=str(tmp_path / "t-"))  # fmt: skip
    pop.add_reporter(checkpointer)
    pop.run(xor_eval_genomes, 3)
    assert [p.rsplit("-", 1)[1] for p in checkpointer.saved] == ["1", "2", "3"]
    assert restore_checkpoint(checkpointer.saved[-1]).generation == 3


def test_broken_json_inside_the_gzip_names_the_file(tmp_path):
    pop = Population(_config(), seed=1)
    save_checkpoint(pop, tmp_path / "good")
    text = gzip.decompress((tmp_path / "good").read_bytes())
    cases = {
        "truncated": (text[: len(text) // 3], "ends early"),
        "nested": (b"[" * 100_000 + b"]" * 100_000, "nested too deeply"),
        "latin1": (b'{"format": "caf\xe9"}', "not UTF-8"),
        "nan": (text.replace(b'"threshold":', b'"threshold":NaN,"was":', 1), "NaN"),
    }
    for name, (data, detail) in cases.items():
        (tmp_path / name).write_bytes(gzip.compress(data))
        with pytest.raises(CheckpointError) as info:
            restore_checkpoint(tmp_path / name)
        assert str(info.value).startswith(f"{tmp_path / name}: not a valid JSON file"), name
        assert detail in str(info.value), name
