"""BufferedRandom hands out the generator's own numbers, in order, block by block."""

import numpy as np

from neatlite.rng import BufferedRandom


def test_numbers_are_the_generators_block_in_order():
    block = np.random.default_rng(7).random(8)
    buffered = BufferedRandom(np.random.default_rng(7), block=8)
    got = [buffered.random(), *buffered.random(3).tolist(), buffered.random()]
    assert got == block[:5].tolist()
    # a request that does not fit the rest of the block starts a fresh block
    rng = np.random.default_rng(7)
    rng.random(8)
    assert buffered.random(4).tolist() == rng.random(8)[:4].tolist()


def test_normals_and_determinism():
    a = BufferedRandom(np.random.default_rng(3), block=16)
    b = BufferedRandom(np.random.default_rng(3), block=16)
    seq_a = [a.standard_normal() for _ in range(40)] + a.standard_normal(5).tolist()
    seq_b = [b.standard_normal() for _ in range(40)] + b.standard_normal(5).tolist()
    assert seq_a == seq_b and len(set(seq_a)) == 45
    assert np.random.default_rng(3).standard_normal(16)[:3].tolist() == seq_a[:3]


def test_large_requests_and_permutation():
    buffered = BufferedRandom(np.random.default_rng(0), block=4)
    assert buffered.random(10).shape == (10,)
    assert sorted(buffered.permutation(5).tolist()) == [0, 1, 2, 3, 4]
