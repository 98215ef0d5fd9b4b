"""The genome: node genes, connection genes, a fitness; creation, invariants and JSON files.

Keys follow neat-python: inputs ``-1..-n`` (no gene), outputs ``0..m-1``, hidden nodes from
``m`` upward, a connection keyed by its ``(in, out)`` pair. ``Genome.validate`` is the invariant
checker the property tests run after every mutation.

Implements: Stanley & Miikkulainen (2002), sec. 3.1 (genetic encoding) and sec. 3.4 (starting
minimally: uniform initial topologies), with neat-python's ``initial_connection`` modes.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any

from neatlite import limits, records
from neatlite.activations import ACTIVATIONS
from neatlite.aggregations import AGGREGATIONS
from neatlite.attributes import new_connection_gene, new_node_gene
from neatlite.config import GenomeSection
from neatlite.errors import FileReadError, FitnessError, GenomeError, GenomeFileError
from neatlite.fileio import atomic_write_text, parse_json, read_limited
from neatlite.genes import HIDDEN, OUTPUT, ConnectionGene, NodeGene
from neatlite.graphs import find_cycle
from neatlite.innovation import InnovationTracker
from neatlite.records import RecordError
from neatlite.rng import Random

GENOME_FORMAT = "neatlite-genome"
GENOME_VERSION = 1


class Genome:
    """One individual: its genes and (once evaluated) its fitness.

    Attributes:
        key: the genome id, unique within a run.
        nodes: output and hidden node genes by node key.
        connections: connection genes by ``(in, out)``.
        fitness: set by the fitness function; ``None`` before evaluation.

    Implements: Stanley & Miikkulainen (2002), sec. 3.1, Fig. 2 (genotype).
    """

    __slots__ = ("key", "nodes", "connections", "fitness")

    def __init__(self, key: int) -> None:
        self.key = key
        self.nodes: dict[int, NodeGene] = {}
        self.connections: dict[tuple[int, int], ConnectionGene] = {}
        self.fitness: float | None = None

    # creation ------------------------------------------------------------------------------
    @classmethod
    def create(cls, key: int, gc: GenomeSection, rng: Random, tracker: InnovationTracker) -> Genome:
        """A new genome of the initial topology that ``gc.initial_connection`` names.

        Hidden nodes of the initial topology get the same keys ``m .. m + num_hidden - 1`` in
        every genome, and each initial connection the same innovation number, so the
        initial population is homologous.
        """
        genome = cls(key)
        for k in gc.output_keys:
            genome.nodes[k] = new_node_gene(k, OUTPUT, gc, rng)
        for k in range(gc.num_outputs, gc.num_outputs + gc.num_hidden):
            genome.nodes[k] = new_node_gene(k, HIDDEN, gc, rng)
        for pair in initial_connection_pairs(gc, rng):
            innovation = tracker.connection_innovation(*pair)
            genome.connections[pair] = new_connection_gene(pair, innovation, gc, rng)
        return genome

    def copy(self, key: int | None = None) -> Genome:
        """A gene-by-gene copy (fitness kept), optionally under a new key."""
        twin = Genome(self.key if key is None else key)
        twin.nodes = {k: n.copy() for k, n in self.nodes.items()}
        twin.connections = {k: c.copy() for k, c in self.connections.items()}
        twin.fitness = self.fitness
        return twin

    def size(self) -> tuple[int, int]:
        """``(number of output and hidden nodes, number of enabled connections)``."""
        return len(self.nodes), sum(1 for c in self.connections.values() if c.enabled)

    def __repr__(self) -> str:
        n, c = self.size()
        return f"Genome(key={self.key}, fitness={self.fitness}, nodes={n}, enabled_conns={c})"

    def __str__(self) -> str:
        lines = [f"Genome {self.key}  fitness {self.fitness}", "Nodes:"]
        for n in self.nodes.values():
            lines.append(
                f"  {n.key:>4} {n.kind:<6} bias={n.bias:+.3f} response={n.response:+.3f} "
                f"{n.activation}/{n.aggregation}"
            )
        lines.append("Connections:")
        for c in sorted(self.connections.values(), key=lambda c: c.innovation):
            state = "" if c.enabled else "  (disabled)"
            lines.append(
                f"  #{c.innovation:<4} {c.key[0]:>4} -> {c.key[1]:<4} {c.weight:+.3f}{state}"
            )
        return "\n".join(lines)

    # invariants ----------------------------------------------------------------------------
    def validate(self, gc: GenomeSection) -> None:
        """Check every invariant; raise ``GenomeError`` naming the first one broken.

        Invariants: all output nodes present with kind output; hidden keys >= num_outputs
        with kind hidden; every connection keyed by its own pair, from an input or a node to
        a node; innovation numbers unique within the genome; finite attributes and known
        function names; no cycle among all connections (enabled or not) when feed_forward.
        """
        _check_nodes(self, gc)
        _check_connections(self, gc)
        if gc.feed_forward and (cycle := find_cycle(self.connections)) is not None:
            raise GenomeError(
                f"genome {self.key}: feed-forward genome has a cycle through nodes {cycle} "
                "(disabled connections count: re-enabling one must stay acyclic)"
            )

    # files ---------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """Plain data, readable JSON: nodes and connections as lists of records."""
        fitness = self.fitness
        return {
            "format": GENOME_FORMAT,
            "version": GENOME_VERSION,
            "key": self.key,
            "fitness": float(fitness) if fitness is not None and math.isfinite(fitness) else None,
            "nodes": [
                {
                    "key": n.key,
                    "kind": n.kind,
                    "bias": n.bias,
                    "response": n.response,
                    "activation": n.activation,
                    "aggregation": n.aggregation,
                }
                for n in self.nodes.values()
            ],
            "connections": [
                {
                    "in": c.key[0],
                    "out": c.key[1],
                    "weight": c.weight,
                    "enabled": c.enabled,
                    "innovation": c.innovation,
                }
                for c in self.connections.values()
            ],
        }

    @classmethod
    def from_dict(cls, data: Any, source: str = "<dict>") -> Genome:
        """Rebuild a genome from ``to_dict()`` output.

        Every field must have the type ``to_dict`` writes (no conversion: ``"5"`` is not 5,
        ``"no"`` is not a bool), numbers must be finite, and no node key or connection pair
        may appear twice. Whether the genome fits a config is ``validate``'s question.

        Raises:
            GenomeFileError: not a neatlite genome record; the message names ``source`` and
                the field.
        """
        if not isinstance(data, dict) or data.get("format") != GENOME_FORMAT:
            raise GenomeFileError(f"{source}: not a neatlite genome (no format {GENOME_FORMAT!r})")
        if data.get("version") != GENOME_VERSION:
            raise GenomeFileError(
                f"{source}: genome format version {data.get('version')!r}, "
                f"this neatlite reads version {GENOME_VERSION}"
            )
        for field, limit_name in (("nodes", "MAX_NODES"), ("connections", "MAX_CONNECTIONS")):
            records = data.get(field)
            if isinstance(records, list) and len(records) > limits.limit(limit_name):
                message = limits.beyond(f"{field} in the genome", len(records), limit_name)
                raise GenomeFileError(f"{source}: {message}")
        try:
            return _genome_from_record(cls, data)
        except RecordError as exc:
            raise GenomeFileError(f"{source}: {exc}") from None

    def save(self, path: str | os.PathLike) -> None:
        """Write the genome as indented JSON, atomically."""
        atomic_write_text(os.fspath(path), json.dumps(self.to_dict(), indent=1) + "\n")

    @classmethod
    def load(cls, path: str | os.PathLike, config=None) -> Genome:
        """Read a genome JSON file; with a ``Config`` (or GenomeSection) also validate it.

        Raises:
            GenomeFileError: unreadable, not JSON, not a neatlite genome, or invalid for config.
        """
        path = os.fspath(path)
        try:
            data = parse_json(read_limited(path, "MAX_GENOME_FILE_BYTES"), path)
        except FileReadError as exc:
            raise GenomeFileError(str(exc)) from None
        genome = cls.from_dict(data, source=path)
        if config is not None:
            gc = getattr(config, "genome", config)
            try:
                genome.validate(gc)
            except GenomeError as exc:
                raise GenomeFileError(f"{path}: genome does not fit the config: {exc}") from None
        return genome


def _genome_from_record(cls: type[Genome], data: Any) -> Genome:
    """Build a genome from a ``to_dict`` record, reading each field with its exact type."""
    genome = cls(records.integer(data, "key", "genome"))
    genome.fitness = records.number(data, "fitness", "genome", optional=True)
    for index, record in enumerate(records.items(data, "nodes", "genome")):
        node = _node_from_record(record, f"genome.nodes[{index}]")
        if node.key in genome.nodes:
            raise RecordError(f"genome.nodes[{index}].key: node {node.key} appears twice")
        genome.nodes[node.key] = node
    for index, record in enumerate(records.items(data, "connections", "genome")):
        conn = _connection_from_record(record, f"genome.connections[{index}]")
        if conn.key in genome.connections:
            message = f"connection {conn.key} appears twice"
            raise RecordError(f"genome.connections[{index}]: {message}")
        genome.connections[conn.key] = conn
    return genome


def _node_from_record(record: object, where: str) -> NodeGene:
    kind = records.text(record, "kind", where)
    if kind not in (OUTPUT, HIDDEN):
        raise RecordError(f"{where}.kind: expected 'output' or 'hidden', got {kind!r}")
    return NodeGene(
        records.integer(record, "key", where),
        kind,
        records.number(record, "bias", where),
        records.number(record, "response", where),
        records.text(record, "activation", where),
        records.text(record, "aggregation", where),
    )


def _connection_from_record(record: object, where: str) -> ConnectionGene:
    pair = (records.integer(record, "in", where), records.integer(record, "out", where))
    return ConnectionGene(
        pair,
        records.number(record, "weight", where),
        records.boolean(record, "enabled", where),
        records.integer(record, "innovation", where, low=0),
    )


def fitness_of(genome: Genome) -> float:
    """``genome.fitness``, which must be set: the genome has been evaluated.

    Raises:
        FitnessError: the fitness is unset.
    """
    if genome.fitness is None:
        raise FitnessError(f"genome {genome.key}: fitness is None; evaluate the genome first")
    return genome.fitness


def initial_connection_pairs(gc: GenomeSection, rng: Random) -> list[tuple[int, int]]:
    """The ``(in, out)`` pairs of a new genome for the mode ``gc.initial_connection``.

    ``fs_neat*``: one random input wired to all outputs (``_hidden``: and to hidden nodes);
    ``full_nodirect``/``full``: inputs to hidden, hidden to outputs, or inputs to outputs when
    there are no hidden nodes; ``full_direct``: additionally inputs straight to outputs;
    ``partial*``: the same candidates as the full mode, a random ``fraction`` of them kept.
    Recurrent genomes (feed_forward false) also get a self-loop on every non-input node in
    the full and partial modes.

    Implements: neat-python's initial_connection modes; Stanley & Miikkulainen (2002), sec. 3.4
    (minimal initial structure).
    """
    mode = gc.connection_mode
    hidden = list(range(gc.num_outputs, gc.num_outputs + gc.num_hidden))
    outputs = gc.output_keys
    if mode == "unconnected":
        return []
    if mode.startswith("fs_neat"):
        chosen = gc.input_keys[int(rng.random() * gc.num_inputs)]
        targets = outputs + hidden if mode == "fs_neat_hidden" else outputs
        return [(chosen, o) for o in targets]
    direct = mode.endswith("_direct")
    if hidden:
        pairs = [(i, h) for i in gc.input_keys for h in hidden]
        pairs += [(h, o) for h in hidden for o in outputs]
        if direct:
            pairs += [(i, o) for i in gc.input_keys for o in outputs]
    else:
        pairs = [(i, o) for i in gc.input_keys for o in outputs]
    if not gc.feed_forward:
        pairs += [(k, k) for k in outputs + hidden]
    fraction = gc.connection_fraction
    if fraction is not None:  # a partial mode
        keep = int(round(fraction * len(pairs)))
        order = rng.permutation(len(pairs))[:keep]
        pairs = [pairs[i] for i in sorted(order.tolist())]
    return pairs


def _check_nodes(genome: Genome, gc: GenomeSection) -> None:
    gid = genome.key
    for k in gc.output_keys:
        node = genome.nodes.get(k)
        if node is None or node.kind != OUTPUT:
            raise GenomeError(f"genome {gid}: output node {k} missing or not of kind output")
    for k, node in genome.nodes.items():
        if node.key != k:
            raise GenomeError(f"genome {gid}: node stored under {k} has key {node.key}")
        if k >= gc.num_outputs and node.kind != HIDDEN:
            raise GenomeError(f"genome {gid}: node {k} >= num_outputs must be hidden")
        if k < 0:
            raise GenomeError(f"genome {gid}: node {k} has an input key but a gene")
        for name, value in (("bias", node.bias), ("response", node.response)):
            if not math.isfinite(value):
                raise GenomeError(f"genome {gid}: node {k} has a non-finite {name} ({value})")
        for kind, name, known in (
            ("activation", node.activation, ACTIVATIONS),
            ("aggregation", node.aggregation, AGGREGATIONS),
        ):
            if name not in known:
                raise GenomeError(
                    f"genome {gid}: node {k} has an unknown function name: {kind} {name!r} "
                    f"(known: {', '.join(sorted(known))})"
                )


def _check_connections(genome: Genome, gc: GenomeSection) -> None:
    gid, inputs = genome.key, set(gc.input_keys)
    seen_innovations: dict[int, tuple[int, int]] = {}
    for pair, conn in genome.connections.items():
        if conn.key != pair:
            raise GenomeError(f"genome {gid}: connection stored under {pair} has key {conn.key}")
        a, b = pair
        if not (a in inputs or a in genome.nodes) or b not in genome.nodes:
            raise GenomeError(f"genome {gid}: connection {pair} touches a missing node")
        if conn.innovation in seen_innovations:
            other = seen_innovations[conn.innovation]
            raise GenomeError(
                f"genome {gid}: innovation {conn.innovation} used by {other} and {pair}"
            )
        seen_innovations[conn.innovation] = pair
        if not math.isfinite(conn.weight):
            raise GenomeError(
                f"genome {gid}: connection {pair} has a non-finite weight ({conn.weight})"
            )
