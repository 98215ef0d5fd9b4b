"""Act + update throughput of qlearn on the study's table shape (11, 11, 11, 11, 11) x 6.

Run from the repository root:

    python benchmarks/bench_qlearn.py            # 200,000 steps per variant, best of 3
    python benchmarks/bench_qlearn.py --steps 50000 --repeats 1

Variants, each doing one epsilon-greedy action and one Q-learning update per step:

- numpy reference: the textbook numpy code (``q[s].max()``, ``np.flatnonzero`` for ties,
  ``rng.random()`` per draw), written here as the baseline;
- QLearner.act + QLearner.update: the library's two calls;
- QLearner.step_update: the fused call ``train`` uses;
- Discretizer + step_update: the same, from 5 raw radar floats per step;
- train() loop: the whole loop over a trivial env replaying the observations.

States are drawn uniformly from the table (warm: from 2,000 distinct states, as on a track
where a policy revisits states; cold: from all 161,051, mostly first visits).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from qlearn import Discretizer, QLearner, train

SHAPE, N_ACTIONS = (11, 11, 11, 11, 11), 6
ALPHA, GAMMA, EPSILON = 0.8, 0.99, 0.1


def workload(steps: int, distinct: int | None, seed: int = 0):
    """States, rewards and the raw radar readings that discretize to those states."""
    rng = np.random.default_rng(seed)
    pool = rng.integers(0, 11, size=(distinct or steps, 5))
    states = pool[rng.integers(0, len(pool), size=steps)] if distinct else pool
    radars = states * 20.0 + rng.uniform(0, 19.9, size=states.shape)
    return [tuple(s) for s in states.tolist()], rng.normal(size=steps).tolist(), radars


def numpy_reference(states, rewards):
    q = np.zeros(SHAPE + (N_ACTIONS,))
    rng = np.random.default_rng(1)
    for k in range(len(states) - 1):
        s, s2 = states[k], states[k + 1]
        if rng.random() < EPSILON:
            a = int(rng.integers(N_ACTIONS))
        else:
            row = q[s]
            a = int(rng.choice(np.flatnonzero(row == row.max())))
        target = rewards[k] + GAMMA * q[s2].max()
        q[s + (a,)] += ALPHA * (target - q[s + (a,)])


def fresh() -> QLearner:
    return QLearner(SHAPE, N_ACTIONS, alpha=ALPHA, gamma=GAMMA, epsilon=EPSILON, seed=1)


def act_then_update(states, rewards):
    agent = fresh()
    for k in range(len(states) - 1):
        a = agent.act(states[k])
        agent.update(states[k], a, rewards[k], states[k + 1], False)


def fused(states, rewards):
    agent = fresh()
    a = agent.act(states[0])
    for k in range(len(states) - 1):
        a = agent.step_update(states[k], a, rewards[k], states[k + 1], False)


def discretized(radars, rewards):
    agent, d = fresh(), Discretizer(0, 220, 11, dims=5)
    obs = list(radars)
    s = d(obs[0])
    a = agent.act(s)
    for k in range(len(obs) - 1):
        s2 = d(obs[k + 1])
        a = agent.step_update(s, a, rewards[k], s2, False)
        s = s2


class ReplayEnv:
    """Plays back pre-made observations and rewards as one long episode."""

    def __init__(self, radars, rewards):
        self.obs, self.rewards = list(radars), rewards

    def reset(self, *, seed=None, options=None):
        self.t = 0
        return self.obs[0], {}

    def step(self, action):
        self.t += 1
        return self.obs[self.t], self.rewards[self.t - 1], False, False, {}


def whole_loop(radars, rewards):
    env = ReplayEnv(radars, rewards)
    train(env, fresh(), 1, max_steps=len(rewards) - 1, state_of=Discretizer(0, 220, 11, dims=5))


def best_rate(fn, args, steps: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - t0)
    return (steps - 1) / min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description="qlearn act+update throughput")
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"table {SHAPE} x {N_ACTIONS}, {args.steps} steps per run, best of {args.repeats}")
    print(f"{'variant':34s} {'warm steps/s':>14s} {'cold steps/s':>14s}")
    data = {
        name: workload(args.steps, distinct) for name, distinct in (("warm", 2000), ("cold", None))
    }
    variants = [
        ("numpy reference", numpy_reference, lambda w: (w[0], w[1])),
        ("QLearner.act + update", act_then_update, lambda w: (w[0], w[1])),
        ("QLearner.step_update (fused)", fused, lambda w: (w[0], w[1])),
        ("Discretizer + step_update", discretized, lambda w: (w[2], w[1])),
        ("train() loop, replay env", whole_loop, lambda w: (w[2], w[1])),
    ]
    for name, fn, pick in variants:
        rates = [best_rate(fn, pick(data[k]), args.steps, args.repeats) for k in ("warm", "cold")]
        print(f"{name:34s} {rates[0]:14,.0f} {rates[1]:14,.0f}", flush=True)


if __name__ == "__main__":
    main()
