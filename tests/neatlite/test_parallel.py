"""ParallelEvaluator: a process pool gives exactly the serial result."""

from concurrent.futures import ThreadPoolExecutor

from neatlite.config import Config, GenomeSection, NeatSection
from neatlite.parallel import ParallelEvaluator
from neatlite.population import Population


def _config():
    return Config(neat=NeatSection(pop_size=24, fitness_threshold=1e9),
                  genome=GenomeSection(num_inputs=2, num_outputs=1))  # fmt: skip


def test_process_pool_run_equals_serial_run(xor_eval_genome, xor_eval_genomes):
    serial = Population(_config(), seed=4)
    serial.run(xor_eval_genomes, 3)
    parallel = Population(_config(), seed=4)
    with ParallelEvaluator(xor_eval_genome, num_workers=2) as evaluator:
        parallel.run(evaluator.evaluate, 3)
        assert evaluator.executor is not None
    assert evaluator.executor is None  # the pool it created is shut down
    assert [g.to_dict() for g in parallel.population.values()] == [
        g.to_dict() for g in serial.population.values()
    ]
    assert parallel.best_genome.fitness == serial.best_genome.fitness


def test_any_executor_and_fitness_order():
    pop = Population(_config(), seed=0)
    genomes = list(pop.population.items())
    with ThreadPoolExecutor(3) as pool:
        evaluator = ParallelEvaluator(lambda g, config: float(g.key), executor=pool)
        evaluator.evaluate(genomes, pop.config)
        evaluator.close()  # not ours: must not shut it down
        assert pool.submit(lambda: 1).result() == 1
    assert [g.fitness for _, g in genomes] == [float(k) for k, _ in genomes]
