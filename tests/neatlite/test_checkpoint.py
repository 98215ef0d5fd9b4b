"""Checkpoints: a resumed run ends exactly where the uninterrupted one does."""

import gzip
import json
import pickle

import pytest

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


@pytest.mark.slow
def test_resumed_run_ends_where_the_uninterrupted_run_ends(tmp_path, xor_eval_genomes):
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


def test_manual_save_at_any_point_resumes_exactly(tmp_path, xor_eval_genomes):
    a = Population(_config(), seed=2)
    a.run(xor_eval_genomes, 3)
    save_checkpoint(a, tmp_path / "now")
    b = restore_checkpoint(tmp_path / "now")
    assert _state(a) == _state(b)
    a.run(xor_eval_genomes, 4)
    b.run(xor_eval_genomes, 4)
    assert _state(a) == _state(b)


def test_reporters_are_not_saved_and_config_can_be_replaced(tmp_path, xor_eval_genomes):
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


def test_time_interval_saves_every_generation_when_zero(tmp_path, xor_eval_genomes):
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


@pytest.fixture
def good_checkpoint(tmp_path, xor_eval_genomes):
    """The JSON document of a checkpoint of 6 generations, to tamper with."""
    pop = Population(_config(), seed=4)
    pop.run(xor_eval_genomes, 6)
    save_checkpoint(pop, tmp_path / "good")
    return json.loads(gzip.decompress((tmp_path / "good").read_bytes()))


def _first_connection(data):
    return next(g for g in data["population"] if g["connections"])["connections"][0]


def _dangle(data):
    data["population"][0]["connections"].append(
        {"in": -1, "out": 999, "weight": 0.5, "enabled": True, "innovation": 0}
    )


def _duplicate(data):
    data["population"][1] = data["population"][0]


def _collide(data):
    data["next_genome_key"] = max(g["key"] for g in data["population"])


def _two_species(data):
    a, b = data["species_set"]["species"][:2]
    b["members"].append(a["members"][0])


def _unplaced(data):
    data["species_set"]["species"][0]["members"].pop()


TAMPERED = {
    "negative generation": (lambda d: d.update(generation=-5), "checkpoint.generation: .*>= 0"),
    "generation as text": (lambda d: d.update(generation="5"), "generation: expected an integer"),
    "generation as float": (lambda d: d.update(generation=5.7), "generation: expected an integer"),
    "duplicate genome keys": (_duplicate, r"population\[1\]\.key: genome \d+ appears twice"),
    "dangling connection": (_dangle, r"population\[0\].*\(-1, 999\) touches a missing node"),
    "genome key collision": (_collide, "next_genome_key: .*the next child would get the key"),
    "innovation collision": (
        lambda d: d["tracker"].update(next_innovation=0),
        "tracker.next_innovation: 0, but innovation .* in use",
    ),
    "weight as text": (
        lambda d: _first_connection(d).update(weight="0.5"),
        r"population\[\d+\]: genome.connections\[0\].weight: expected a number, got str",
    ),
    "enabled as text": (
        lambda d: _first_connection(d).update(enabled="no"),
        "enabled: expected true or false, got str 'no'",
    ),
    "key as float": (
        lambda d: d["population"][0].update(key=3.0),
        r"population\[0\]: genome.key: expected an integer, got float",
    ),
    "member missing": (
        lambda d: d["species_set"]["species"][0]["members"].append(10**6),
        r"species\[0\].members: genome 1000000 is not in the population",
    ),
    "member of two species": (_two_species, "is also in species"),
    "genome in no species": (_unplaced, "of the population is in no species"),
    "bad threshold": (lambda d: d["species_set"].update(threshold=-1.0), "threshold: .*> 0"),
    "bad rng state": (
        lambda d: d.update(rng_state={"bit_generator": "PCG64", "state": 5}),
        "checkpoint.rng_state: not a state of numpy's PCG64 generator",
    ),
    "species from the future": (
        lambda d: d["species_set"]["species"][0].update(created=10**6),
        r"species\[0\]: created 1000000",
    ),
    "no config": (lambda d: d.pop("config"), "the field 'config' is missing"),
}


@pytest.mark.parametrize("case", list(TAMPERED))
def test_a_checkpoint_that_would_load_wrong_is_refused_naming_file_and_field(
    tmp_path, case, good_checkpoint
):
    data = good_checkpoint
    change, message = TAMPERED[case]
    change(data)
    path = tmp_path / "tampered"
    path.write_bytes(gzip.compress(json.dumps(data).encode()))
    with pytest.raises(CheckpointError, match=message) as info:
        restore_checkpoint(path)
    assert str(info.value).startswith(f"{path}: ")


@pytest.mark.slow
def test_every_checkpoint_of_a_long_run_passes_the_checks(tmp_path, xor_eval_genomes):
    config = _config().replace(stagnation={"max_stagnation": 3}, neat={"reset_on_extinction": True})
    pop = Population(config, seed=3)
    checkpointer = Checkpointer(1, filename_prefix=str(tmp_path / "ck-"))
    pop.add_reporter(checkpointer)
    pop.run(xor_eval_genomes, 25)
    assert len(checkpointer.saved) == 25
    for path in checkpointer.saved:
        restored = restore_checkpoint(path)
        assert restored.generation == int(path.rsplit("-", 1)[1])
