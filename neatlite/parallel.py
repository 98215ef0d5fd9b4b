"""Evaluate genomes concurrently through any ``concurrent.futures.Executor``.

``ParallelEvaluator(eval_function).evaluate`` is a drop-in ``eval_genomes`` for
``Population.run``. ``eval_function(genome, config) -> float`` must be a picklable (top-level)
function when a process pool is used. Genomes are sent in chunks (a few per worker) so that the
per-task overhead stays small, and fitnesses are assigned in the population's order, so a
parallel run gives exactly the same result as the serial run with the same seed.

Beyond one machine, pass any executor with the same interface, e.g. a ``dask.distributed``
cluster::

    from dask.distributed import Client
    client = Client("scheduler-address:8786")
    evaluator = ParallelEvaluator(eval_genome, executor=client.get_executor())

(neatlite does not import dask; the executor is only used through ``submit`` and
``Future.result``.)

Implements: neat-python's ``ParallelEvaluator(num_workers, eval_function)`` idea on the
standard ``concurrent.futures`` interface.
"""

from __future__ import annotations

import os
from concurrent.futures import Executor, ProcessPoolExecutor


def _evaluate_chunk(eval_function, genomes: list, config) -> list[float]:
    return [eval_function(genome, config) for genome in genomes]


class ParallelEvaluator:
    """Evaluates a population's genomes on an executor's workers.

    Args:
        eval_function: ``f(genome, config) -> float``, the fitness of one genome.
        executor: any ``concurrent.futures.Executor``; by default a ``ProcessPoolExecutor``
            with ``num_workers`` processes, created on first use and shut down by ``close``.
        num_workers: worker count for the default pool (default: ``os.cpu_count()``).
        chunks_per_worker: how many tasks each worker gets per generation.

    Implements: concurrent fitness evaluation over concurrent.futures.
    """

    def __init__(
        self,
        eval_function,
        executor: Executor | None = None,
        num_workers: int | None = None,
        chunks_per_worker: int = 2,
    ) -> None:
        self.eval_function = eval_function
        self.num_workers = num_workers or os.cpu_count() or 1
        self.chunks_per_worker = max(1, chunks_per_worker)
        self._owns_executor = executor is None
        self.executor = executor

    def _get_executor(self) -> Executor:
        if self.executor is None:
            self.executor = ProcessPoolExecutor(max_workers=self.num_workers)
        return self.executor

    def evaluate(self, genomes: list, config) -> None:
        """Set ``genome.fitness`` for every ``(genome_id, genome)`` in ``genomes``."""
        if not genomes:
            return
        executor = self._get_executor()
        n_chunks = min(len(genomes), self.num_workers * self.chunks_per_worker)
        size = -(-len(genomes) // n_chunks)
        chunks = [genomes[i : i + size] for i in range(0, len(genomes), size)]
        futures = [
            executor.submit(_evaluate_chunk, self.eval_function, [g for _, g in chunk], config)
            for chunk in chunks
        ]
        for chunk, future in zip(chunks, futures, strict=True):
            for (_, genome), fitness in zip(chunk, future.result(), strict=True):
                genome.fitness = fitness

    __call__ = evaluate

    def close(self) -> None:
        """Shut down the executor if this evaluator created it."""
        if self._owns_executor and self.executor is not None:
            self.executor.shutdown()
            self.executor = None

    def __enter__(self) -> ParallelEvaluator:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
