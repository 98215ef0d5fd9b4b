"""Fast Q-learning for the study: the whole training episode compiled with numba.

``FusedQTrainer`` trains K ``qlearn.QLearner`` s (seeds, or seeds x hyper-parameters) on one
track with one compiled loop (``study.fastq.kernel``): the car's step, the crash test, the
radars, laps and reward of ``sim.RaceEnv``, the discretizer, epsilon-greedy and the update of
``qlearn``. It gives exactly what ``qlearn.train`` on a ``RaceEnv`` gives, bit for bit
(tests/study/test_fastq.py), which stays the readable reference.

numba is optional (``pip install '.[fast]'``): without it the same kernel runs as plain
Python, correct but slow (``HAVE_NUMBA`` tells which).

Modules: ``jit`` (numba or not), ``tables`` (the course as arrays), ``kernel`` (the compiled
episode), ``stream`` (random numbers in, ``BufferedUniform`` state out), ``trainer``.
"""

from study.fastq.jit import HAVE_NUMBA
from study.fastq.trainer import FusedQTrainer, reward_id

__all__ = ["HAVE_NUMBA", "FusedQTrainer", "reward_id"]
