"""The study's Q-learner on the car, K seeds: the fused numba trainer against K sequential runs.

Run from the repository root (numba needed: ``pip install -e '.[fast]'``):

    python benchmarks/bench_qlearn_car.py                          # 10 seeds, episodes 0..999
    python benchmarks/bench_qlearn_car.py --from-episode 15000 --episodes 10
    python benchmarks/bench_qlearn_car.py --no-numba 20            # also the kernel as Python

Both sides train the same episodes of ``study qlearn --preset paper`` on map1_loop (the
study's reward, Table I's schedules, ``max_steps`` 2000) for seeds 0..K-1, one after the other
in this process:

(a) the reference, as ``study qlearn`` trains: for each seed in turn, ``RaceEnv`` +
    ``qlearn.train`` (one core);
(b) ``study.fastq.FusedQTrainer`` with the K learners (``--threads``, default one per core).

With ``--from-episode W`` the learners first train W episodes with the fused trainer (timed
and reported, not compared), and both sides then start from copies of them: late episodes are
long (the car laps) and visit more of the table. The script checks that both sides end with
the same tables, bit for bit, and prints env steps/s, wall and CPU time of each and their
ratio. Both sides are set up before timing starts (the course's build, the fused trainer's
table copies and numba's compile or cache load are printed apart). ``--no-numba N`` also
times N episodes of learner 0 through the same kernel run as plain Python (a subprocess
without numba). The projection of a paper run scales the timed rate to the paper run's steps;
early episodes are short, so it is pessimistic unless ``--from-episode`` is large.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from qlearn import QConfig, QLearner, train
from sim import RaceEnv
from sim.actions import STUDY_ACTIONS
from study.fastq import HAVE_NUMBA, FusedQTrainer, kernel
from study.q_state import STUDY_STATE

PAPER_STEPS_PER_SEED = 35.5e6
"""Env steps of one ``study qlearn --preset paper`` run on map1_loop (README, bench_study.py)."""


def clone(agent: QLearner) -> QLearner:
    return QLearner.from_header(agent.q.copy(), agent.header())


def timed(fn):
    wall, cpu = time.perf_counter(), time.process_time()
    result = fn()
    return result, time.perf_counter() - wall, time.process_time() - cpu


def reference(agents, cfg):
    """The reference's runs, ready: one RaceEnv per seed (the course is built once)."""
    envs = [RaceEnv("map1_loop", max_steps=cfg.max_steps, reward="study") for _ in agents]

    def run(episodes):
        return [
            train(env, agent, episodes, state_of=STUDY_STATE.discretizer())
            for env, agent in zip(envs, agents)
        ]

    return run


def fused(agents, cfg, threads):
    """The fused trainer, ready (its tables copied, its kernel loaded)."""
    return FusedQTrainer("map1_loop", agents, max_steps=cfg.max_steps, threads=threads).train


def line(label, steps, wall, cpu):
    print(
        f"{label:<34} {steps:>12,} steps  wall {wall:8.2f} s  cpu {cpu:8.2f} s  "
        f"{steps / wall:>12,.0f} steps/s (wall)  {steps / cpu:>12,.0f} per cpu s"
    )


PLAIN = """
import sys, time
sys.modules["numba"] = None
from qlearn import QConfig, QLearner
from study.fastq import HAVE_NUMBA, FusedQTrainer, kernel
assert not HAVE_NUMBA
agent = QLearner.load(sys.argv[1])
trainer = FusedQTrainer("map1_loop", [agent], max_steps=QConfig.paper().max_steps)
wall, cpu = time.perf_counter(), time.process_time()
steps = sum(trainer.train(int(sys.argv[2]))[0].lengths)
print(steps, time.perf_counter() - wall, time.process_time() - cpu)
"""


def plain_python(agent: QLearner, episodes: int):
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "learner.npz"
        agent.save(path)
        done = subprocess.run(
            [sys.executable, "-c", PLAIN, str(path), str(episodes)],
            capture_output=True, text=True, check=True, cwd=Path(__file__).parents[1],
        )  # fmt: skip
    steps, wall, cpu = done.stdout.split()
    return int(steps), float(wall), float(cpu)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10, help="learners K (seeds 0..K-1)")
    parser.add_argument("--episodes", type=int, default=1000, help="episodes timed per seed")
    parser.add_argument("--from-episode", type=int, default=0, help="train this many first")
    parser.add_argument("--threads", type=int, default=None, help="fused trainer threads")
    parser.add_argument("--no-numba", type=int, default=0, metavar="N",
                        help="also time N episodes of the kernel as plain Python")  # fmt: skip
    args = parser.parse_args(argv)
    if not HAVE_NUMBA:
        print("numba is not installed: pip install -e '.[fast]'")
        return 1
    import numba

    cfg = QConfig.paper()
    names = [a.name for a in STUDY_ACTIONS]
    print(f"numba {numba.__version__}, {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.1f}; map1_loop, paper preset, {args.seeds} seeds")  # fmt: skip
    _, wall, _ = timed(lambda: RaceEnv("map1_loop"))
    print(f"course (tables) ready in {wall:.1f} s")
    disc = STUDY_STATE.discretizer()
    probe = [cfg.make_learner(len(names), names, 0, discretizer=disc)]
    _, wall, _ = timed(lambda: fused(probe, cfg, 1)(1))
    stats = kernel.train_learner.stats
    how = "compiled: cold cache" if stats.cache_misses else "loaded from numba's cache"
    print(f"trainer and kernel ready in {wall:.1f} s ({how})")

    agents = [
        cfg.make_learner(len(names), names, seed, discretizer=disc) for seed in range(args.seeds)
    ]
    if args.from_episode:
        hs, wall, cpu = timed(lambda: fused(agents, cfg, args.threads)(args.from_episode))
        line(
            f"fused, episodes 0..{args.from_episode - 1}",
            sum(sum(h.lengths) for h in hs),
            wall,
            cpu,
        )
    last = args.from_episode + args.episodes - 1
    print(f"timed: episodes {args.from_episode}..{last} of each seed")
    ref_agents, fused_agents = [clone(a) for a in agents], [clone(a) for a in agents]
    run_reference, run_fused = reference(ref_agents, cfg), fused(fused_agents, cfg, args.threads)
    ref, ref_wall, ref_cpu = timed(lambda: run_reference(args.episodes))
    got, wall, cpu = timed(lambda: run_fused(args.episodes))
    steps = sum(sum(h.lengths) for h in ref)
    assert steps == sum(sum(h.lengths) for h in got)
    assert all(np.array_equal(a.q, b.q) for a, b in zip(ref_agents, fused_agents))
    line(f"(a) reference, {args.seeds} runs in turn", steps, ref_wall, ref_cpu)
    line(f"(b) fused, {args.seeds} learners", steps, wall, cpu)
    print(f"ratio (b)/(a): {ref_wall / wall:.1f}x wall, {ref_cpu / cpu:.1f}x cpu; tables equal")
    if args.no_numba:
        plain = plain_python(clone(agents[0]), args.no_numba)
        line(f"(c) fused as plain Python, seed 0, {args.no_numba} episodes", *plain)
    paper = args.seeds * PAPER_STEPS_PER_SEED
    print(f"projected `study qlearn --preset paper --seeds {args.seeds}` training: "
          f"{args.seeds} x {PAPER_STEPS_PER_SEED / 1e6:.1f} M steps at {steps / wall:,.0f} "
          f"steps/s = {paper * wall / steps:.0f} s; the reference at its rate: "
          f"{paper * ref_wall / steps:.0f} s")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
