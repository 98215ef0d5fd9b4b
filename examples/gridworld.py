"""Q-learning on Sutton & Barto's cliff walk, checked against the exact Q* from value iteration.

Run from the repository root (a second or two):

    python examples/gridworld.py                  # 4 x 12 cliff, 500 episodes
    python examples/gridworld.py --out runs/grid  # also write history, plots and the table
    python examples/gridworld.py --seeds 8        # 8 seeds at once with train_batch

The update uses alpha = 1, which makes it the study's eq. (1), Q(s,a) = r + gamma max Q(s',a');
on a deterministic world that is enough to reach Q* exactly. Epsilon decays linearly from 1 to
0.1 over the first half of training.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from qlearn import BatchQLearner, LinearDecay, QLearner, evaluate, plots, train, train_batch
from qlearn.mdp import (
    GRID_ACTIONS,
    TabularEnv,
    TabularMDP,
    TabularVectorEnv,
    cliff_gridworld,
    reachable,
    value_iteration,
)

ARROWS = {"up": "^", "right": ">", "down": "v", "left": "<"}


def policy_picture(agent: QLearner, rows: int, cols: int) -> str:
    """The greedy action of every cell as an arrow; C marks the cliff, G the goal."""
    lines = []
    for r in range(rows):
        cells = []
        for c in range(cols):
            s = r * cols + c
            if r == rows - 1 and 0 < c < cols - 1:
                cells.append("C")
            elif s == rows * cols - 1:
                cells.append("G")
            else:
                cells.append(ARROWS[GRID_ACTIONS[agent.greedy(s)]])
        lines.append(" ".join(cells))
    return "\n".join(lines)


def many_seeds(mdp: TabularMDP, args: argparse.Namespace, epsilon: LinearDecay) -> int:
    """Seeds seed .. seed + n - 1 in lockstep: learner k is the run ``--seed seed + k`` gives."""
    seeds = [args.seed + k for k in range(args.seeds)]
    batch = BatchQLearner(
        mdp.n_states, mdp.n_actions, seeds=seeds, alpha=1.0, gamma=args.gamma, epsilon=1.0
    )
    env = TabularVectorEnv(mdp, len(seeds))
    histories = train_batch(env, batch, args.episodes, max_steps=200, epsilon=epsilon, seed=seeds)
    q_star = value_iteration(mdp, args.gamma)
    live = reachable(mdp) & ~mdp.terminal
    for k, history in enumerate(histories):
        error = float(np.abs(batch.q[k][live] - q_star[live]).max())
        print(
            f"seed {seeds[k]}: mean reward of the last 100 training episodes "
            f"{np.mean(history.returns[-100:]):.2f}, max |Q - Q*| {error:.2e}"
        )
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--rows", type=int, default=4)
    parser.add_argument("--cols", type=int, default=12)
    parser.add_argument("--gamma", type=float, default=0.95)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=None, help="directory for files")
    parser.add_argument("--seeds", type=int, default=1, help="learners trained at once")
    args = parser.parse_args(argv)

    mdp = cliff_gridworld(args.rows, args.cols)
    env = TabularEnv(mdp)
    epsilon = LinearDecay(1.0, 0.1, max(1, args.episodes // 2))
    if args.seeds > 1:
        return many_seeds(mdp, args, epsilon)
    agent = QLearner(
        mdp.n_states,
        mdp.n_actions,
        alpha=1.0,
        gamma=args.gamma,
        epsilon=1.0,
        seed=args.seed,
        action_names=GRID_ACTIONS,
    )
    history = train(env, agent, args.episodes, max_steps=200, epsilon=epsilon, seed=args.seed)
    test = evaluate(env, agent, 1, max_steps=200)

    q_star = value_iteration(mdp, args.gamma)
    live = reachable(mdp) & ~mdp.terminal
    error = float(np.abs(agent.q[live] - q_star[live]).max())
    print(policy_picture(agent, args.rows, args.cols))
    print(f"mean reward of the last 100 training episodes: {np.mean(history.returns[-100:]):.2f}")
    print(f"greedy return: {test.returns[0]:g} (optimal: {-(args.cols + 1)})")
    print(f"max |Q - Q*| over reachable states: {error:.2e}")
    if args.out is not None:
        history.to_csv(args.out / "train.csv")
        history.to_json(args.out / "train.json")
        plots.plot_training(history, args.out / "train.png", window=max(1, args.episodes // 20))
        agent.save(args.out / "agent.npz")
        print(f"wrote {args.out}/train.csv, train.json, train.png, agent.npz")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
