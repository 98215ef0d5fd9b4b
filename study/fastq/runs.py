"""``train_q_batch``: many ``study qlearn`` runs on one track at once, with the fused trainer.

Each run (a seed, or a seed with its own QConfig) gets its own run folder holding exactly the
files ``study.q_run.run_qlearning`` writes (``qconfig.json``, ``qtable.npz``, ``train.csv`` /
``train.json``, ``test.csv``, ``summary.json``, the two figures), with the same contents: the
fused trainer trains as ``qlearn.train`` does, bit for bit. Only wall times differ: a row's
``seconds`` is the batch's wall time when the episode ended, shared by the runs that trained
side by side (episodes of one unit of work share its time in proportion to their steps).

Saving: at the end of every unit of work (``save_every`` episodes) of a run, when at least
``save_seconds`` have passed since its last save, the run's new log rows are appended to
``train.jsonl`` and then its table is saved (atomically). The table's episode count is the
commit point: resuming keeps that many rows, so an interrupted batch resumes bit for bit. On
the way out (the end, Ctrl-C, an error) every run is saved in full, as ``run_qlearning`` saves.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from qlearn import EpisodeRecord, QConfig, QLearner
from sim import STUDY_ACTIONS, Action, Track
from study.anytime import BestTable, CurvePlan
from study.evaluate import TEST_JITTER
from study.fastq.jit import HAVE_NUMBA
from study.fastq.trainer import FusedQTrainer
from study.q_run import (
    PARTIAL_ROWS,
    SAVE_EVERY,
    EpisodeLog,
    finish_qlearning,
    run_qlearning,
    save_training,
    start_learner,
)
from study.q_state import STUDY_STATE
from study.runs import write_atomic


class BatchLog:
    """The callback of ``FusedQTrainer.train`` for study runs: each run's training log
    (``study.q_run.EpisodeLog``: its episodes' History and wall times), one progress line for
    the whole batch, and the periodic saves."""

    def __init__(
        self, outs: Sequence[Path], previous: Sequence[list[dict]], total: int,
        save_seconds: float, show: bool,
    ) -> None:  # fmt: skip
        self.outs = list(outs)
        self.logs = [EpisodeLog(p) for p in previous]
        self.seconds_before = [log.last_seconds for log in self.logs]
        self.elapsed_at = [0.0] * len(self.outs)  # batch time of each run's last unit
        self.saved_rows = [None] * len(self.outs)  # rows already in train.jsonl (None: no file)
        self.saved_at = [time.perf_counter()] * len(self.outs)
        self.save_seconds, self.show, self.total = save_seconds, show, total
        self.done = sum(len(p) for p in previous)
        self.next_line = self._threshold(self.done)
        self.started = time.perf_counter()
        self.keepers: list = [None] * len(self.outs)  # study.anytime.BestTable per run, if any

    def _threshold(self, done: int) -> int:
        step = max(1, self.total // 20)
        return (done // step + 1) * step

    def add(self, k: int, records: list[EpisodeRecord]) -> None:
        """Log run k's newly trained episodes."""
        testing = sum(keeper.seconds for keeper in self.keepers if keeper is not None)
        now = time.perf_counter() - self.started - testing  # training time, tests left out
        before, steps = self.elapsed_at[k], sum(r.length for r in records) or 1
        spent = 0
        log = self.logs[k]
        log.history.extend(records)
        for record in records:
            spent += record.length
            log.seconds.append(self.seconds_before[k] + before + (now - before) * spent / steps)
        self.elapsed_at[k] = now
        self.done += len(records)

    def __call__(self, k: int, records: list[EpisodeRecord], agent: QLearner) -> None:
        self.add(k, records)
        if self.keepers[k] is not None:
            self.keepers[k].after(agent, lambda a: self.checkpoint(k, a))
        if self.show and (self.done >= self.next_line or self.done == self.total):
            elapsed = time.perf_counter() - self.started
            steps = sum(log.env_steps for log in self.logs)
            print(
                f"[qlearn x{len(self.outs)}] {self.done}/{self.total} episodes, "
                f"{steps / max(elapsed, 1e-9):,.0f} env steps/s  elapsed {elapsed:.0f}s",
                flush=True,
            )
            self.next_line = self._threshold(self.done)
        if time.perf_counter() - self.saved_at[k] >= self.save_seconds:
            self.checkpoint(k, agent)

    def checkpoint(self, k: int, agent: QLearner) -> None:
        """Run k's rows into ``train.jsonl`` (appended), then its table: consistent on disk."""
        path, saved = self.outs[k] / PARTIAL_ROWS, self.saved_rows[k]
        lines = "".join(json.dumps(r) + "\n" for r in self.logs[k].rows(saved or 0))
        if saved is None:  # the first save of this process: the whole log, atomically
            write_atomic(path, lines)
        else:
            with open(path, "a", encoding="utf-8") as fh:
                fh.write(lines)
                fh.flush()
                os.fsync(fh.fileno())
        agent.save(self.outs[k] / "qtable.npz")
        self.saved_rows[k], self.saved_at[k] = len(self.logs[k]), time.perf_counter()


def train_q_batch(
    track: Track,
    outs: Sequence[Path],
    cfgs: Sequence[QConfig],
    *,
    reward: str = "study",
    step_budget: int | None = None,
    resume: bool = False,
    save_every: int = SAVE_EVERY,
    save_seconds: float = 60.0,
    progress: bool = True,
    test_jitter: float = TEST_JITTER,
    threads: int | None = None,
    curves: Sequence[CurvePlan | None] | None = None,
    actions: tuple[Action, ...] = STUDY_ACTIONS,
    draw_figures: bool = True,
) -> list[dict[str, Any]]:
    """Train and test one study Q-learner per (``outs[k]``, ``cfgs[k]``) on ``track``, each
    as ``run_qlearning(track, outs[k], cfg=cfgs[k], ...)`` would (its seed is
    ``cfgs[k].seed``), all at once; returns their summaries.

    ``curves[k]`` (``study.anytime``) is run k's budget-point plan, as ``run_qlearning``'s
    ``curve``: units of work end at its points, where the table is validated and tested.
    Every run drives ``actions`` and draws its figures unless not ``draw_figures``
    (``run_qlearning``'s).

    Without numba the runs are made one after another by ``run_qlearning`` itself (the same
    results, at the reference's speed).

    Raises:
        ValueError: ``outs`` and ``cfgs`` differ in length, a reward the fused
            kernel does not compute, or a plan driving other actions.
    """
    if len(outs) != len(cfgs):
        raise ValueError(f"{len(outs)} outs and {len(cfgs)} cfgs given")
    curves = list(curves) if curves is not None else [None] * len(outs)
    if len(curves) != len(outs):
        raise ValueError(f"{len(curves)} curve plans given for {len(outs)} runs")
    if any(plan is not None and plan.actions != tuple(actions) for plan in curves):
        raise ValueError("a budget-point plan drives other actions than the runs")
    common = dict(step_budget=step_budget, resume=resume, progress=progress,
                  test_jitter=test_jitter, reward=reward, actions=tuple(actions),
                  draw_figures=draw_figures)  # fmt: skip
    if not HAVE_NUMBA:
        print("numba is not installed (pip install '.[fast]'): the runs train one by one")
        return [
            run_qlearning(track, out, cfg=cfg, save_every=save_every, curve=curve, **common)
            for out, cfg, curve in zip(outs, cfgs, curves)
        ]
    outs = [Path(o) for o in outs]
    started = [
        start_learner(out, cfg, resume, STUDY_STATE, actions) for out, cfg in zip(outs, cfgs)
    ]
    agents = [agent for agent, _ in started]
    total = sum(cfg.train_episodes for cfg in cfgs)
    log = BatchLog(outs, [rows for _, rows in started], total, save_seconds, progress)
    log.keepers = [
        None if plan is None else BestTable(out, plan, STUDY_STATE.discretizer(), agent)
        for out, plan, agent in zip(outs, curves, agents)
    ]
    stops = sorted({p for plan in curves if plan is not None for p in plan.points})
    trainer = FusedQTrainer(
        track, agents, max_steps=[cfg.max_steps for cfg in cfgs], reward=reward, actions=actions,
        step_budget=step_budget, stops=stops, threads=threads, unit=save_every,
    )  # fmt: skip
    remaining = [cfg.train_episodes - a.episodes_trained for cfg, a in zip(cfgs, agents)]
    log.started = time.perf_counter()  # the clock of training, as run_qlearning's
    try:
        trainer.train(remaining, callback=log)
    finally:  # also on Ctrl-C: every run keeps its finished episodes, table and log together
        for k, records in enumerate(trainer.records):
            log.add(k, records[len(log.logs[k]) - len(started[k][1]) :])
            if remaining[k] > 0:
                save_training(outs[k], agents[k], log.logs[k].rows())
    for k, keeper in enumerate(log.keepers):  # points a run ended before: its final agents
        if keeper is not None:
            keeper.after(agents[k], lambda a, k=k: save_training(outs[k], a, log.logs[k].rows()),
                         True)  # fmt: skip
    return [
        finish_qlearning(
            out, agent, cfg, track, runlog, test_jitter, reward, keeper, actions, draw_figures
        )
        for out, agent, cfg, runlog, keeper in zip(outs, agents, cfgs, log.logs, log.keepers)
    ]
