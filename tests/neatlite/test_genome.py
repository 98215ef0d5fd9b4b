"""Genome: initial topologies, the invariant checker, JSON files."""

import json

import numpy as np
import pytest

from neatlite.errors import GenomeError, GenomeFileError
from neatlite.genome import Genome
from neatlite.graphs import has_cycle
from neatlite.innovation import InnovationTracker


@pytest.fixture
def create_genome(small_config):
    """``create_genome(mode, key=1, seed=0, **genome)``: a new genome of initial connection
    ``mode`` on ``small_config(**genome)``, and that config's genome section."""

    def create(mode, key=1, seed=0, **genome):
        gc = small_config(initial_connection=mode, **genome).genome
        tracker = InnovationTracker(0, gc.num_outputs + gc.num_hidden)
        return Genome.create(key, gc, np.random.default_rng(seed), tracker), gc

    return create


def test_full_without_hidden_connects_every_input_to_every_output(create_genome):
    g, gc = create_genome("full")
    assert set(g.connections) == {(i, o) for i in (-1, -2, -3) for o in (0, 1)}
    assert sorted(g.nodes) == [0, 1] and all(n.kind == "output" for n in g.nodes.values())
    assert sorted(c.innovation for c in g.connections.values()) == list(range(6))
    g.validate(gc)


def test_full_nodirect_and_full_direct_with_hidden(create_genome):
    g, gc = create_genome("full_nodirect", num_hidden=1)
    assert set(g.connections) == {(-1, 2), (-2, 2), (-3, 2), (2, 0), (2, 1)}
    assert g.nodes[2].kind == "hidden"
    g2, _ = create_genome("full_direct", num_hidden=1)
    assert set(g2.connections) == set(g.connections) | {
        (i, o) for i in (-1, -2, -3) for o in (0, 1)
    }


def test_partial_keeps_the_rounded_fraction(create_genome):
    g, gc = create_genome("partial_direct 0.5", num_hidden=1)
    assert len(g.connections) == round(0.5 * 11)
    full, _ = create_genome("full_direct", num_hidden=1)
    assert set(g.connections) <= set(full.connections)


def test_fs_neat_uses_one_input(create_genome):
    g, _ = create_genome("fs_neat_nohidden", seed=4)
    inputs = {a for a, _ in g.connections}
    assert len(inputs) == 1 and {b for _, b in g.connections} == {0, 1}
    h, _ = create_genome("fs_neat_hidden", num_hidden=2)
    assert {b for _, b in h.connections} == {0, 1, 2, 3}


def test_unconnected_and_recurrent_self_loops(create_genome):
    g, _ = create_genome("unconnected")
    assert g.connections == {}
    r, gc = create_genome("full", feed_forward=False)
    assert (0, 0) in r.connections and (1, 1) in r.connections
    r.validate(gc)


def test_initial_population_is_homologous(small_config):
    config = small_config()
    tracker = InnovationTracker(0, 2)
    rng = np.random.default_rng(1)
    a = Genome.create(1, config.genome, rng, tracker)
    b = Genome.create(2, config.genome, rng, tracker)
    assert {k: c.innovation for k, c in a.connections.items()} == {
        k: c.innovation for k, c in b.connections.items()
    }
    assert [c.weight for c in a.connections.values()] != [c.weight for c in b.connections.values()]


@pytest.mark.parametrize(
    "break_it, message",
    [
        (lambda g: g.nodes.pop(1), "output node 1"),
        (lambda g: g.connections.__setitem__((-1, 9), g.connections.pop((-1, 0))), "stored under"),
        (lambda g: setattr(g.connections[(-1, 0)], "innovation", 1), "innovation 1"),
        (lambda g: setattr(g.connections[(-1, 0)], "weight", float("nan")), "non-finite"),
        (lambda g: setattr(g.nodes[0], "activation", "swish"), "unknown function"),
    ],
)
def test_validate_names_the_broken_invariant(break_it, message, make_genome, small_config):
    g = make_genome(7, [(0, 0.0), (1, 0.0)], [(-1, 0, 0.5, True, 0), (-2, 1, 0.5, True, 1)],
                    num_outputs=2)  # fmt: skip
    gc = small_config().genome
    g.validate(gc)
    break_it(g)
    with pytest.raises(GenomeError, match=message):
        g.validate(gc)


def test_validate_rejects_a_cycle_and_dangling_connection(make_genome, small_config):
    gc = small_config().genome
    g = make_genome(3, [(0, 0), (1, 0), (2, 0), (3, 0)],
                    [(2, 3, 1.0, True, 0), (3, 2, 1.0, False, 1)], num_outputs=2)  # fmt: skip
    with pytest.raises(GenomeError, match=r"cycle through nodes \[2, 3\]"):  # disabled 3->2
        g.validate(gc)
    assert has_cycle(g.connections)
    h = make_genome(4, [(0, 0), (1, 0)], [(-1, 5, 1.0, True, 0)], num_outputs=2)
    with pytest.raises(GenomeError, match="missing node"):
        h.validate(gc)


def test_json_round_trip(tmp_path, create_genome, small_config):
    g, gc = create_genome("full_direct", num_hidden=1)
    g.fitness = 1.25
    g.connections[(-1, 0)].enabled = False
    path = tmp_path / "winner.json"
    g.save(path)
    loaded = Genome.load(path, small_config(num_hidden=1))
    assert loaded.to_dict() == g.to_dict()
    assert json.loads(path.read_text())["format"] == "neatlite-genome"


def test_load_rejects_corrupt_foreign_and_misfit_files(tmp_path, create_genome, small_config):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(GenomeFileError, match="not a valid JSON"):
        Genome.load(bad)
    bad.write_text(json.dumps({"hello": 1}))
    with pytest.raises(GenomeFileError, match="not a neatlite genome"):
        Genome.load(bad)
    g, _ = create_genome("full")
    data = g.to_dict()
    del data["connections"][0]["weight"]
    bad.write_text(json.dumps(data))
    with pytest.raises(GenomeFileError, match=r"connections\[0\]: the field 'weight' is missing"):
        Genome.load(bad)
    g.save(bad)
    with pytest.raises(GenomeFileError, match="does not fit"):
        Genome.load(bad, small_config(num_outputs=3))
    with pytest.raises(GenomeFileError, match="cannot read"):
        Genome.load(tmp_path / "absent.json")


def test_broken_json_files_name_the_file_and_what_is_wrong(tmp_path, create_genome):
    g, _ = create_genome("full")
    good = tmp_path / "good.json"
    g.save(good)
    raw = good.read_bytes()
    cases = {
        "truncated": (raw[: len(raw) // 2], "ends early"),
        "binary": (b"\x89PNG\r\n\x1a\n\x00", "byte 0x89 at offset 0 is not UTF-8"),
        "nested": (b"[" * 100_000 + b"]" * 100_000, "nested too deeply"),
        "nan": (raw.replace(b'"weight": ', b'"weight": NaN, "was": ', 1), "NaN"),
        "huge_int": (raw.replace(b'"key": 1', b'"key": 1' + b"0" * 5000, 1), "digits"),
    }
    for name, (data, detail) in cases.items():
        path = tmp_path / f"{name}.json"
        path.write_bytes(data)
        with pytest.raises(GenomeFileError) as info:
            Genome.load(path)
        assert str(info.value).startswith(f"{path}: not a valid JSON file"), name
        assert detail in str(info.value), name


def test_wrong_types_in_a_genome_file_are_refused_not_converted(tmp_path, create_genome):
    g, _ = create_genome("full")
    path = tmp_path / "g.json"

    def refused(change, message):
        data = g.to_dict()
        change(data)
        path.write_text(json.dumps(data))
        with pytest.raises(GenomeFileError, match=message) as info:
            Genome.load(path)
        assert str(info.value).startswith(f"{path}: ")

    refused(lambda d: d.update(key="1"), "genome.key: expected an integer, got str '1'")
    refused(lambda d: d.update(key=True), "genome.key: expected an integer, got bool")
    refused(lambda d: d["connections"][0].update(enabled="no"), "enabled: expected true or false")
    refused(lambda d: d["connections"][0].update(weight=None), r"connections\[0\].weight: expected")
    refused(lambda d: d["nodes"][0].update(kind="input"), "kind: expected 'output' or 'hidden'")
    refused(lambda d: d["nodes"].append(dict(d["nodes"][0])), "node 0 appears twice")
    refused(lambda d: d["connections"].append(dict(d["connections"][0])), "appears twice")
    refused(lambda d: d.update(nodes={}), r"genome.nodes: expected a list \(\[...\]\), got dict")
