"""Phenotypes: networks decoded from genomes, for one genome or a whole population."""

from neatlite.nn.batch import BatchNetwork
from neatlite.nn.decode import NetworkPlan, NetworkStructureError, NodeEval, decode_genome
from neatlite.nn.feed_forward import FeedForwardNetwork, NetworkInputError

__all__ = [
    "BatchNetwork",
    "FeedForwardNetwork",
    "NetworkInputError",
    "NetworkPlan",
    "NetworkStructureError",
    "NodeEval",
    "decode_genome",
]
