"""When the reliability tests interrupt a child: seeded random moments, spread over a window.

A module, not a fixture: the moments parametrize the tests, at collection time."""

import numpy as np


def stratified_delays(seed: int, span: float, n: int = 3) -> list[float]:
    """``n`` seeded random moments in ``[0, span)`` s, one in each ``n``-th of it: an early, a
    middle and a late interruption, each at a random point of its part (independent draws
    can bunch up: five of them once put every NEAT kill between 2.4 and 3.1 s)."""
    rng = np.random.default_rng(seed)
    return [round((k + rng.uniform()) * span / n, 3) for k in range(n)]
