"""Size limits, checked before anything large is built or read, each one a constant you can raise.

A typo in a config file (``pop_size = 10000000000``) or a hostile file (a gzip bomb posing as a
checkpoint) must give a clear error at once, not minutes of work and then a ``MemoryError``.
Every check reads the constant when it runs, so raising one takes effect immediately::

    import neatlite.limits
    neatlite.limits.MAX_POP_SIZE = 1_000_000

=============================  =====================  =========================================
limit                          default                checked by
=============================  =====================  =========================================
``MAX_POP_SIZE``               100,000 genomes        ``[NEAT] pop_size``; a checkpoint's
                                                      population
``MAX_NODES``                  100,000 per genome     ``num_inputs + num_outputs + num_hidden``;
                                                      node genes of a genome file or checkpoint
``MAX_CONNECTIONS``            1,000,000 per genome   the initial topology's connections; the
                                                      connection genes of a genome file
``MAX_CONFIG_FILE_BYTES``      1 MiB                  ``Config.from_file``
``MAX_GENOME_FILE_BYTES``      64 MiB                 ``Genome.load``
``MAX_CHECKPOINT_FILE_BYTES``  64 MiB (gzip)          ``restore_checkpoint``, before reading
``MAX_CHECKPOINT_JSON_BYTES``  256 MiB (unzipped)     ``restore_checkpoint``, while unzipping
=============================  =====================  =========================================

A checkpoint of the study's paper preset (200 genomes of the car's size) is far below 1 MiB.

Implements: the project's rule that bad input gets a clear error before any large allocation.
"""

from __future__ import annotations

import sys

MAX_POP_SIZE = 100_000
MAX_NODES = 100_000
MAX_CONNECTIONS = 1_000_000
MAX_CONFIG_FILE_BYTES = 1 << 20
MAX_GENOME_FILE_BYTES = 64 << 20
MAX_CHECKPOINT_FILE_BYTES = 64 << 20
MAX_CHECKPOINT_JSON_BYTES = 256 << 20


def limit(name: str) -> int:
    """The current value of the limit ``name`` (``"MAX_POP_SIZE"``, ...)."""
    return getattr(sys.modules[__name__], name)


def beyond(what: str, size: int, name: str) -> str:
    """The message for ``size`` above the limit ``name``: the size, the limit, the override."""
    return (
        f"{what} {size:,} is more than the limit of {limit(name):,} "
        f"(raise neatlite.limits.{name} to allow it)"
    )
