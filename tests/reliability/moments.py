"""When the reliability tests interrupt a child: seeded random moments, spread over the run.

A moment is a fraction of the child's own run, not a number of seconds: the tests measure how
long the never-stopped run lasted on this machine (``conftest.timed_straight_run``) and signal
at that fraction of it. Fixed seconds went stale when the machine changed: on a machine about
2.5 times faster than the one they were chosen on, two of three ``study qlearn`` kills came after
the run had ended, and most ``study neat`` and ``study compare`` kills hit a finished child.

A module, not a fixture: the moments parametrize the tests, at collection time."""

import numpy as np


def stratified_fractions(seed: int, n: int = 3) -> list[float]:
    """``n`` seeded random fractions of a run, one in each ``n``-th of ``[0, 1)``: an early, a
    middle and a late interruption, each at a random point of its part (independent draws
    can bunch up: five of them once put every NEAT kill between 2.4 and 3.1 s)."""
    rng = np.random.default_rng(seed)
    return [round((k + rng.uniform()) / n, 3) for k in range(n)]
