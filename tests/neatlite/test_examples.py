import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

from neatlite.config import Config
from neatlite.population import Population

ROOT = Path(__file__).resolve().parents[2]
XOR = ROOT / "examples" / "xor.py"


def run_xor(*args):
    return subprocess.run(
        [sys.executable, str(XOR), "--quiet", *args],
        capture_output=True,
        text=True,
        timeout=120,
        cwd=ROOT,
    )


def load_example():
    spec = importlib.util.spec_from_file_location("xor_example", XOR)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_xor_example_solves_and_prints_the_winner(tmp_path):
    result = run_xor("--seed", "1", "--generations", "150", "--draw", str(tmp_path))
    assert result.returncode == 0, result.stdout + result.stderr
    assert "solved: fitness" in result.stdout
    for case in ["(0.0, 0.0)", "(0.0, 1.0)", "(1.0, 0.0)", "(1.0, 1.0)"]:
        assert f"input {case}" in result.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fitness.png", "net.png", "species.png"]


@pytest.mark.slow
def test_xor_example_fails_loudly_when_the_budget_is_too_small():
    # generation 0 has no hidden node, and no single sigmoid unit computes XOR
    result = run_xor("--seed", "1", "--generations", "1")
    assert result.returncode == 1
    assert "NOT solved" in result.stdout


@pytest.mark.slow
def test_batched_and_per_genome_fitness_are_identical():
    xor = load_example()
    config = Config.from_file(xor.CONFIG_PATH)
    population = Population(config, seed=3)
    population.run(xor.eval_genomes, 12)  # evolve some hidden nodes first
    genomes = list(population.population.items())
    assert any(len(g.nodes) > 1 for _, g in genomes)
    xor.eval_genomes(genomes, config)
    one_by_one = [g.fitness for _, g in genomes]
    xor.eval_genomes_batched(genomes, config)
    assert [g.fitness for _, g in genomes] == one_by_one
    assert all(f <= 4.0 for f in one_by_one)


@pytest.mark.parametrize("bad", ["--generations", "--seed"])
@pytest.mark.slow
def test_xor_example_rejects_bad_arguments(bad):
    assert run_xor(bad, "many").returncode == 2
