"""Config: INI reading and writing, validation errors, frozen sections."""

import dataclasses
import inspect
import re

import pytest

from neatlite.config import SECTIONS, Config, GenomeSection, NeatSection
from neatlite.errors import ConfigError

XOR_INI = """
[NEAT]
fitness_criterion     = max
fitness_threshold     = 3.9
pop_size              = 150
reset_on_extinction   = False
no_fitness_termination = False

[DefaultGenome]
activation_default      = tanh
activation_mutate_rate  = 0.02
activation_options      = tanh sigmoid
aggregation_default     = sum
aggregation_mutate_rate = 0.0
aggregation_options     = sum
bias_init_mean          = 0.0
bias_init_stdev         = 1.0
bias_max_value          = 30.0
bias_min_value          = -30.0
bias_mutate_power       = 0.5
bias_mutate_rate        = 0.7
bias_replace_rate       = 0.1
compatibility_disjoint_coefficient = 1.0
compatibility_weight_coefficient   = 0.5
conn_add_prob           = 0.5
conn_delete_prob        = 0.5
enabled_default         = True
enabled_mutate_rate     = 0.01
feed_forward            = True
initial_connection      = partial_direct 0.5
node_add_prob           = 0.2
node_delete_prob        = 0.2
num_hidden              = 1
num_inputs              = 5
num_outputs             = 4
response_init_mean      = 1.0
response_init_stdev     = 0.0
response_max_value      = 30.0
response_min_value      = -30.0
response_mutate_power   = 0.0
response_mutate_rate    = 0.0
response_replace_rate   = 0.0
weight_init_mean        = 0.0
weight_init_stdev       = 1.0
weight_max_value        = 30
weight_min_value        = -30
weight_mutate_power     = 0.5
weight_mutate_rate      = 0.8
weight_replace_rate     = 0.1

[DefaultSpeciesSet]
compatibility_threshold = 3.0

[DefaultStagnation]
species_fitness_func = max
max_stagnation       = 10
species_elitism      = 1

[DefaultReproduction]
elitism            = 2
survival_threshold = 0.2
min_species_size   = 2
"""


def test_reads_neat_python_ini(tmp_path):
    path = tmp_path / "xor.ini"
    path.write_text(XOR_INI)
    config = Config.from_file(path)
    assert config.pop_size == 150 and config.fitness_threshold == 3.9
    gc = config.genome_config
    assert gc is config.genome
    assert gc.activation_options == ("tanh", "sigmoid")
    assert gc.input_keys == [-1, -2, -3, -4, -5] and gc.output_keys == [0, 1, 2, 3]
    assert gc.connection_mode == "partial_direct" and gc.connection_fraction == 0.5
    assert gc.weight_max_value == 30.0 and isinstance(gc.weight_max_value, float)
    assert config.stagnation_config.max_stagnation == 10
    assert config.reproduction_config.elitism == 2
    assert gc.single_structural_mutation is False  # omitted -> off (unlike neat-python)


def test_ini_round_trip_is_exact():
    config = Config.from_string(XOR_INI).replace(neat={"fitness_threshold": 0.1 + 0.2})
    again = Config.from_string(config.to_ini())
    assert again == config
    assert again.neat.fitness_threshold == 0.1 + 0.2


def test_extension_keys_written_only_when_used():
    assert "compatibility_excess_coefficient" not in Config().to_ini()
    used = Config().replace(genome={"compatibility_excess_coefficient": 1.0})
    assert "compatibility_excess_coefficient" in used.to_ini()
    assert Config.from_string(used.to_ini()).genome.compatibility_excess_coefficient == 1.0


def test_node_add_splits_disabled_key_loads_here_and_in_neat_python(tmp_path):
    assert "node_add_splits_disabled" not in Config().to_ini()
    text = XOR_INI.replace("[DefaultGenome]", "[DefaultGenome]\nnode_add_splits_disabled = True")
    ours = Config.from_string(text)
    assert ours.genome.node_add_splits_disabled is True
    assert "node_add_splits_disabled" in ours.to_ini()
    assert Config.from_string(ours.to_ini()) == ours
    with pytest.raises(ConfigError, match="node_add_splits_disabled"):
        Config.from_string("[DefaultGenome]\nnode_add_splits_disabled = sometimes\n")
    neat = pytest.importorskip("neat")
    path = tmp_path / "splits.ini"
    path.write_text(text)
    theirs = neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                         neat.DefaultStagnation, str(path))  # fmt: skip
    assert theirs.genome_config.num_inputs == ours.genome.num_inputs


def test_save_writes_file_atomically(tmp_path):
    path = tmp_path / "out.ini"
    Config().save(path)
    assert Config.from_file(path) == Config()
    assert [p.name for p in tmp_path.iterdir()] == ["out.ini"]


def test_unknown_key_names_section_key_value_and_close_match():
    with pytest.raises(ConfigError) as info:
        Config.from_string("[DefaultGenome]\nweight_mutate_rat = 0.8\n", filename="my.ini")
    text = str(info.value)
    assert "my.ini" in text and "[DefaultGenome]" in text and "weight_mutate_rat" in text
    assert "did you mean 'weight_mutate_rate'" in text and "'0.8'" in text
    assert info.value.section == "DefaultGenome" and info.value.key == "weight_mutate_rat"


@pytest.mark.parametrize("section", list(SECTIONS))
def test_unknown_key_rejected_in_every_section(section):
    with pytest.raises(ConfigError, match=section):
        Config.from_string(f"[{section}]\nno_such_key = 1\n")


def test_unknown_section_rejected():
    with pytest.raises(ConfigError, match="DefaultGenom.*did you mean 'DefaultGenome'"):
        Config.from_string("[DefaultGenom]\nnum_inputs = 2\n")


@pytest.mark.parametrize(
    "text, key",
    [
        ("[NEAT]\npop_size = 0\n", "pop_size"),
        ("[NEAT]\npop_size = many\n", "pop_size"),
        ("[NEAT]\nfitness_criterion = best\n", "fitness_criterion"),
        ("[DefaultGenome]\nnum_outputs = 0\n", "num_outputs"),
        ("[DefaultGenome]\nconn_add_prob = 1.5\n", "conn_add_prob"),
        ("[DefaultGenome]\nweight_mutate_rate = -0.1\n", "weight_mutate_rate"),
        ("[DefaultGenome]\nfeed_forward = maybe\n", "feed_forward"),
        ("[DefaultGenome]\ninitial_connection = partial\n", "initial_connection"),
        ("[DefaultGenome]\ninitial_connection = partial 2\n", "initial_connection"),
        ("[DefaultGenome]\ninitial_connection = dense\n", "initial_connection"),
        ("[DefaultGenome]\nactivation_options = tanh swish\n", "activation_options"),
        ("[DefaultGenome]\nactivation_default = relu\n", "activation_default"),
        ("[DefaultGenome]\nweight_min_value = 5\nweight_max_value = 1\n", "weight_min_value"),
        ("[DefaultGenome]\nbias_init_type = cauchy\n", "bias_init_type"),
        ("[DefaultSpeciesSet]\ncompatibility_threshold = 0\n", "compatibility_threshold"),
        ("[DefaultStagnation]\nspecies_fitness_func = sum\n", "species_fitness_func"),
        ("[DefaultReproduction]\nsurvival_threshold = 0\n", "survival_threshold"),
        ("[DefaultReproduction]\nmin_species_size = 0\n", "min_species_size"),
    ],
)
def test_bad_values_name_the_key(text, key):
    with pytest.raises(ConfigError) as info:
        Config.from_string(text)
    assert info.value.key == key and key in str(info.value)
    assert isinstance(info.value, ValueError)


def test_programmatic_wrong_type_rejected():
    with pytest.raises(ConfigError, match="pop_size"):
        NeatSection(pop_size=10.5)
    with pytest.raises(ConfigError, match="feed_forward"):
        GenomeSection(feed_forward=1)
    assert GenomeSection(weight_mutate_rate=1).weight_mutate_rate == 1.0


def test_sections_are_frozen():
    config = Config()
    with pytest.raises(dataclasses.FrozenInstanceError):
        config.genome.weight_mutate_rate = 0.1
    with pytest.raises(ConfigError, match="weight_mutate_rat"):
        config.replace(genome={"weight_mutate_rat": 0.1})


def test_word_values_normalised():
    gc = GenomeSection(structural_mutation_surer="Yes", enabled_default="FALSE")
    assert gc.structural_mutation_surer == "true" and gc.enabled_default == "false"
    assert GenomeSection(single_structural_mutation=True).surer is True
    assert GenomeSection(structural_mutation_surer="off", single_structural_mutation=True).surer \
        is False  # fmt: skip


def test_missing_file_is_config_error(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        Config.from_file(tmp_path / "absent.ini")


def test_accepts_every_neat_python_key():
    neat = pytest.importorskip("neat")
    from neat.genes import DefaultConnectionGene, DefaultNodeGene

    def declared(obj) -> set[str]:
        return set(re.findall(r"ConfigParameter\('(\w+)'", inspect.getsource(obj)))

    genome_keys = declared(neat.genome.DefaultGenomeConfig.__init__)
    genome_keys |= {p.name for p in DefaultNodeGene.get_config_params()}
    genome_keys |= {p.name for p in DefaultConnectionGene.get_config_params()}
    assert len(genome_keys) > 40
    assert genome_keys <= {f.name for f in dataclasses.fields(GenomeSection)}
    neat_keys = {p.name for p in neat.config.Config._Config__params}
    assert neat_keys <= {f.name for f in dataclasses.fields(NeatSection)}
    for section, cls in [("DefaultSpeciesSet", neat.DefaultSpeciesSet),
                         ("DefaultStagnation", neat.DefaultStagnation),
                         ("DefaultReproduction", neat.DefaultReproduction)]:  # fmt: skip
        expected = declared(cls.parse_config)
        assert expected and expected <= {f.name for f in dataclasses.fields(SECTIONS[section])}


def test_written_ini_loads_in_neat_python(tmp_path):
    neat = pytest.importorskip("neat")
    from neatlite.presets import study_table2

    ours = study_table2()
    path = tmp_path / "table2.ini"
    ours.save(path)
    theirs = neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                         neat.DefaultStagnation, str(path))  # fmt: skip
    assert theirs.pop_size == 200
    assert theirs.genome_config.conn_add_prob == ours.genome.conn_add_prob
    assert theirs.genome_config.activation_options == list(ours.genome.activation_options)
    assert theirs.stagnation_config.max_stagnation == 10
    assert theirs.reproduction_config.elitism == 2


def test_species_assignment_key_loads_validates_and_is_written_only_when_first(tmp_path):
    assert Config().species_set.species_assignment == "closest"
    assert Config.from_string(XOR_INI).species_set.species_assignment == "closest"
    assert "species_assignment" not in Config().to_ini()
    text = XOR_INI.replace("[DefaultSpeciesSet]", "[DefaultSpeciesSet]\nspecies_assignment = First")
    ours = Config.from_string(text)
    assert ours.species_set.species_assignment == "first"
    assert "species_assignment                   = first" in ours.to_ini()
    assert Config.from_string(ours.to_ini()) == ours
    with pytest.raises(ConfigError) as info:
        Config.from_string("[DefaultSpeciesSet]\nspecies_assignment = nearest\n", "x.ini")
    err = info.value
    assert (err.section, err.key, err.value) == ("DefaultSpeciesSet", "species_assignment",
                                                 "nearest")  # fmt: skip
    assert err.allowed == "closest, first"
    assert "x.ini" in str(err) and "closest, first" in str(err)
    neat = pytest.importorskip("neat")
    path = tmp_path / "first.ini"
    path.write_text(ours.to_ini())
    with pytest.raises(Exception, match="species_assignment"):  # neat-python 2.0 rejects it
        neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                    neat.DefaultStagnation, str(path))  # fmt: skip
    path.write_text(Config.from_string(XOR_INI).to_ini())
    theirs = neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                         neat.DefaultStagnation, str(path))  # fmt: skip
    assert theirs.species_set_config.compatibility_threshold == 3.0


def _without_section(text: str, name: str) -> str:
    parts = re.split(r"(?m)^(?=\[)", text)
    return "".join(part for part in parts if not part.startswith(f"[{name}]"))


@pytest.mark.parametrize("name", list(SECTIONS))
def test_a_missing_section_names_the_file_and_the_section(tmp_path, name):
    path = tmp_path / "cut.ini"
    path.write_text(_without_section(XOR_INI, name))
    with pytest.raises(ConfigError) as info:
        Config.from_file(path)
    text = str(info.value)
    assert text.startswith(f"{path}: missing section [{name}]")
    assert info.value.filename == str(path)
    neat = pytest.importorskip("neat")
    with pytest.raises(Exception, match=name):  # neat-python refuses it too
        neat.Config(neat.DefaultGenome, neat.DefaultReproduction, neat.DefaultSpeciesSet,
                    neat.DefaultStagnation, str(path))  # fmt: skip


def test_an_empty_file_is_not_the_defaults(tmp_path):
    path = tmp_path / "empty.ini"
    path.write_text("")
    with pytest.raises(ConfigError) as info:
        Config.from_file(path)
    assert str(info.value).startswith(
        f"{path}: missing sections [NEAT], [DefaultGenome], [DefaultSpeciesSet], "
        "[DefaultStagnation], [DefaultReproduction]"
    )
    empty_sections = "".join(f"[{name}]\n" for name in SECTIONS)
    assert Config.from_string(empty_sections) == Config()  # present but empty: defaults


@pytest.mark.parametrize("key", ["elitism", "min_species_size"])
def test_a_species_minimum_above_pop_size_is_refused_not_grown_into(tmp_path, key):
    path = tmp_path / "big.ini"
    path.write_text(re.sub(rf"(?m)^{key}\s*=.*$", f"{key} = 1000", XOR_INI))
    with pytest.raises(ConfigError) as info:
        Config.from_file(path)
    err = info.value
    assert (err.filename, err.section, err.key, err.value) == (
        str(path),
        "DefaultReproduction",
        key,
        1000,
    )
    assert f"[DefaultReproduction] {key} = 1000" in str(err) and "pop_size = 150" in str(err)
    with pytest.raises(ConfigError, match=key):
        Config().replace(reproduction={key: 151})
    assert Config().replace(reproduction={key: 150}).reproduction.elitism >= 0  # equal fits
    neat = pytest.importorskip("neat")
    theirs = neat.Population(neat.Config(neat.DefaultGenome, neat.DefaultReproduction,
                                         neat.DefaultSpeciesSet, neat.DefaultStagnation,
                                         str(path)))  # fmt: skip

    def zero(genomes, config):
        for _, genome in genomes:
            genome.fitness = 0.0

    with pytest.raises(
        RuntimeError, match="population size 150 is less than num_species \\* min_species_size"
    ):
        theirs.run(zero, 2)


def test_a_binary_file_is_named_not_a_decode_traceback(tmp_path):
    path = tmp_path / "picture.ini"
    path.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR")
    with pytest.raises(ConfigError) as info:
        Config.from_file(path)
    assert str(info.value) == f"{path}: not a text file: byte 0x89 at offset 0 is not UTF-8"
    latin1 = tmp_path / "latin1.ini"
    latin1.write_bytes(XOR_INI.replace("[NEAT]", "# caf\xe9\n[NEAT]").encode("latin-1"))
    with pytest.raises(ConfigError, match="latin1.ini: not a text file: byte 0xe9"):
        Config.from_file(latin1)
