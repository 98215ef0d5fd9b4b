"""Steps/s of ``train_batch`` (K learners in lockstep) against K sequential ``train`` runs.

Run from the repository root:

    python benchmarks/bench_qlearn_batch.py                  # K = 10, 20 episodes each
    python benchmarks/bench_qlearn_batch.py --learners 10 50 --episodes 10

The task is a random-transition MDP over the study's table, state shape (11,) * 5 and 6
actions, in two implementations that make the same draws: ``RandomWalkEnv`` (one env, pure
Python, as ``train`` steps it) and ``RandomWalkVectorEnv`` (K envs with numpy, same-step
autoreset, as ``train_batch`` steps them). Each step every radar-like component moves by -1, 0
or +1 at random, the action pushes one component (or all down), the reward is
``(sum(s') - 25) / 25``, an episode is terminated with probability 1/1000 per step (a "crash")
and truncated at 2000 steps. Learner k has seed k and env k seed 1000 + k on both sides, so
the script also checks that the K tables come out equal, bit for bit.

Both sides are timed in the same run, one after the other, best of ``--repeats``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from qlearn import BatchQLearner, QLearner, train, train_batch
from qlearn.rng import BufferedUniform, BufferedUniforms

SHAPE, N_ACTIONS, TOP = (11,) * 5, 6, 10
MAX_STEPS, CRASH_CODES, CODES = 2000, 1000, 3**5 * 1000
POWERS = np.array([3**j for j in range(5)])
BIAS = np.vstack([np.eye(5, dtype=np.int64), -np.ones((1, 5), dtype=np.int64)])  # (6, 5)
ALPHA, GAMMA, EPSILON = 0.8, 0.99, 0.1


class RandomWalkEnv:
    """One random-walk env over the study's state space (pure Python)."""

    bias = BIAS.tolist()

    def __init__(self) -> None:
        self.uniforms = BufferedUniform(np.random.default_rng(), 1024)

    def reset(self, *, seed=None, options=None):
        if seed is not None:
            self.uniforms = BufferedUniform(np.random.default_rng(seed), 1024)
        self.t = 0
        self.state = (5, 5, 5, 5, 5)
        return self.state, {}

    def step(self, action):
        moves, crash = divmod(self.uniforms.below(CODES), CRASH_CODES)
        bias = self.bias[action]
        self.state = tuple(
            min(max(s + (moves // 3**j) % 3 - 1 + bias[j], 0), TOP)
            for j, s in enumerate(self.state)
        )
        self.t += 1
        terminated = crash == 0
        truncated = self.t >= MAX_STEPS and not terminated
        return self.state, (sum(self.state) - 25) / 25, terminated, truncated, {}


class RandomWalkVectorEnv:
    """K RandomWalkEnvs stepped with numpy, Gymnasium-style same-step autoreset."""

    metadata = {"autoreset_mode": "SameStep"}

    def __init__(self, num_envs: int) -> None:
        self.num_envs = num_envs
        self.uniforms = BufferedUniforms([np.random.default_rng() for _ in range(num_envs)], 1024)
        self.every = np.arange(num_envs)

    def reset(self, *, seed=None, options=None):
        mask = np.ones(self.num_envs, dtype=bool)
        if options and "reset_mask" in options:
            mask = options["reset_mask"]
        if seed is not None:
            for k in range(self.num_envs):
                self.uniforms.reseed(k, np.random.default_rng(seed + k))
            self.state = np.full((self.num_envs, 5), 5, dtype=np.int64)
            self.t = np.zeros(self.num_envs, dtype=np.int64)
        self.state[mask] = 5
        self.t[mask] = 0
        return self.state.copy(), {}

    def step(self, actions):
        moves, crash = np.divmod(self.uniforms.below(self.every, CODES), CRASH_CODES)
        deltas = (moves[:, None] // POWERS) % 3 - 1 + BIAS[actions]
        self.state = np.minimum(np.maximum(self.state + deltas, 0), TOP)
        self.t += 1
        terminated = crash == 0
        truncated = (self.t >= MAX_STEPS) & ~terminated
        rewards = (self.state.sum(axis=1) - 25) / 25
        info = {}
        ended = terminated | truncated
        if ended.any():
            info = {"final_obs": self.state.copy(), "_final_obs": ended}
            self.state[ended] = 5
            self.t[ended] = 0
        return self.state.copy(), rewards, terminated, truncated, info


def sequential(k_learners: int, episodes: int) -> tuple[list[QLearner], int]:
    agents, steps = [], 0
    for k in range(k_learners):
        agent = QLearner(SHAPE, N_ACTIONS, alpha=ALPHA, gamma=GAMMA, epsilon=EPSILON, seed=k)
        history = train(RandomWalkEnv(), agent, episodes, seed=1000 + k)
        agents.append(agent)
        steps += sum(history.lengths)
    return agents, steps


def batched(k_learners: int, episodes: int) -> tuple[BatchQLearner, int]:
    batch = BatchQLearner(
        SHAPE, N_ACTIONS, seeds=range(k_learners), alpha=ALPHA, gamma=GAMMA, epsilon=EPSILON
    )
    histories = train_batch(RandomWalkVectorEnv(k_learners), batch, episodes, seed=1000)
    return batch, sum(sum(h.lengths) for h in histories)


def best_time(fn, *args, repeats: int):
    best, result = float("inf"), None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = fn(*args)
        best = min(best, time.perf_counter() - t0)
    return best, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--learners", type=int, nargs="+", default=[10])
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    print(f"table {SHAPE} x {N_ACTIONS}, {args.episodes} episodes per learner, best of "
          f"{args.repeats}")  # fmt: skip
    print(
        f"{'K':>4s} {'sequential steps/s':>20s} {'train_batch steps/s':>20s} {'ratio':>7s}  equal"
    )
    for k in args.learners:
        t_seq, (agents, steps_seq) = best_time(sequential, k, args.episodes, repeats=args.repeats)
        t_bat, (batch, steps_bat) = best_time(batched, k, args.episodes, repeats=args.repeats)
        equal = steps_seq == steps_bat and all(
            np.array_equal(agents[j].q, batch.q[j]) for j in range(k)
        )
        rate_seq, rate_bat = steps_seq / t_seq, steps_bat / t_bat
        print(f"{k:4d} {rate_seq:20,.0f} {rate_bat:20,.0f} {rate_bat / rate_seq:7.2f}  {equal}",
              flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
