"""``study qlearn``: the study's tabular Q-learner on RaceEnv (Table I).

State: the five radars, each cut into 11 buckets of 20 px over [0, 220] (a reading of 200 px or
more is bucket 10), as in the Q-learning copies of the tutorial simulator (``int(d / 20)``
clipped to 0..10): ``study.q_state.RadarState``, recorded in the table's metadata under
``"radar_state"``. Actions: the study's six unless another set is given (its name, of
``sim.actions.ACTION_SETS``, recorded under ``"action_set"``). Reward: the study's
(``sim.rewards.study_reward``).

Writes into its run folder: ``qconfig.json`` (the ``QConfig``), ``qtable.npz`` (the table
with its metadata, saved every ``save_every`` episodes and at the end), ``train.csv`` /
``train.json`` (per episode: return, length, laps, checkpoints, distance, epsilon, alpha),
``test.csv``, and the study's two figures: ``train_reward.png`` (average reward per 100
episodes) and ``test_reward.png`` (reward per inference episode). With a budget-point plan
(``curve``, as ``study compare`` gives), also ``qtable_best.npz`` (the best-validated table)
and ``curve.csv`` (``study.anytime``).

Implements: the study, Q-Learning (Table I, eq. (1), the training and inference figures).
"""

from __future__ import annotations

import time
from collections import deque
from pathlib import Path
from typing import Any

from qlearn import History, QConfig, QLearner, plots, train
from sim import RaceEnv, Track
from sim.actions import STUDY_ACTIONS, Action, action_set_name
from study.anytime import BestTable, CurvePlan
from study.budget import StepBudget
from study.evaluate import TEST_JITTER
from study.q_state import STATE_FIELDS, STUDY_STATE, RadarState, recorded_state, split_settings
from study.runs import Progress, RunFolderError, write_csv, write_json
from study.stopping import StopRequest, stop_at_boundary

SAVE_EVERY = 1000
"""Episodes between two saves of a Q-learning run's table and training log when none is
given (``study qlearn --save-every``)."""


def resumed_qconfig(path: Path, **overrides) -> QConfig:
    """The QConfig of a run being resumed: its ``qconfig.json`` with the given overrides.

    More (or fewer) training episodes must not bend the schedules of the episodes already run,
    so ``decay_fraction`` is rescaled to keep the episode at which epsilon and alpha reach their
    floors where it was.

    A ``qconfig.json`` written before the radar fields left ``QConfig`` still loads: its
    ``n_radars``, ``buckets``, ``radar_low`` and ``radar_high`` are a radar state, not QConfig
    fields (``study.q_state.split_settings`` splits them off). The resumed run drives the
    study's state, and ``check_belongs`` holds the saved table to it through the table's own
    record of the same four keys (``study.q_state.recorded_state``).
    """
    import json

    settings, _ = split_settings(json.loads(Path(path).read_text()), str(path))
    base = QConfig.from_dict(settings)
    trained = _trained_episodes(Path(path).parent)
    wanted = overrides.get("train_episodes")
    if wanted is not None and wanted < trained:
        raise RunFolderError(
            f"--resume {Path(path).parent}: {trained} episodes are already trained; "
            f"--episodes {wanted} would undo them (give at least {trained})"
        )
    data = base.to_dict()
    data.update({k: v for k, v in overrides.items() if v is not None})
    if data["train_episodes"] != base.train_episodes:
        data["decay_fraction"] = base.decay_episodes / data["train_episodes"]
    return QConfig.from_dict(data)


def budget_decay_steps(step_budget: int, fraction: float) -> int:
    """The environment step at which epsilon and alpha reach their floors when they decay over
    ``fraction`` of a step budget (``QConfig.decay_steps``; ``study compare``)."""
    return max(1, round(fraction * step_budget))


def _trained_episodes(out: Path) -> int:
    saved = out / "qtable.npz"
    return QLearner.load(saved).episodes_trained if saved.is_file() else 0


class EpisodeLog:
    """A Q-learning run's training log: qlearn's ``History`` of its episodes, and the training
    seconds at the end of each (the study's own column). ``rows()`` are ``train.json``'s
    rows: each episode's ``EpisodeRecord.to_row`` with the study's lap info (``INFO_KEYS``)
    and its seconds. ``run_qlearning``'s ``TrainingLog`` and the batched runs' ``BatchLog``
    (``study.fastq.runs``) each keep one per run."""

    def __init__(self, previous: list[dict] | None = None):
        previous = previous or []  # the rows of the episodes trained before a resume
        self.history = History.from_rows(previous, INFO_KEYS)
        self.seconds = [row.get("seconds", 0.0) for row in previous]

    def __len__(self) -> int:
        return len(self.history)

    @property
    def env_steps(self) -> int:
        return sum(self.history.lengths)

    @property
    def last_seconds(self) -> float:
        """The training seconds at the end of the last episode (0 before the first)."""
        return self.seconds[-1] if self.seconds else 0.0

    def rows(self, start: int = 0) -> list[dict[str, Any]]:
        """The rows of episodes ``start`` (0-based) onwards."""
        return [
            {**episode_row(self.history.record(k)), "seconds": self.seconds[k]}
            for k in range(start, len(self.history))
        ]


class TrainingLog:
    """Callback for ``qlearn.train``: progress lines, periodic saves, budget, first lap, and a
    requested stop (``study.stopping``), all at episode boundaries.

    The episodes themselves are qlearn's: ``history`` is the ``qlearn.History`` that
    ``train(..., history=log.history)`` extends (restored from the rows of a resumed run's
    ``train.json``), and each row of ``train.json`` / ``train.csv`` is its episode's
    ``EpisodeRecord.to_row`` with the study's lap info (``INFO_KEYS``). The log keeps only
    what is the study's own: the training seconds at each episode's end, the saves, the
    budget, the budget-point keeper and the stop request.

    Every ``save_every`` episodes the whole training log is saved with the table
    (``save_training``), so a run killed at any moment resumes from the last save bit for bit.
    """

    def __init__(
        self, out: Path, total: int, save_every: int, step_budget: int | None, show: bool = True,
        previous: list[dict] | None = None,
    ):  # fmt: skip
        self.out, self.save_every = out, save_every
        self.progress = Progress(total, "qlearn", every=max(1, total // 20)) if show else None
        self.log = EpisodeLog(previous)
        self.history = self.log.history  # what ``train`` extends
        self.budget = StepBudget(step_budget, spent=self.log.env_steps)
        self.started = time.perf_counter()
        self.window: deque[float] = deque(maxlen=100)  # the last 100 returns, for progress
        self.done = len(self.history)
        if self.progress is not None:
            self.progress.resumed_at(self.done)
        self.seconds_before = self.log.last_seconds  # training time before a resume
        self.stop: StopRequest | None = None
        self.keeper = None  # study.anytime.BestTable: the budget points' tests, if any

    def rows(self) -> list[dict[str, Any]]:
        """Every episode's row so far, those before a resume included (``train.json``'s)."""
        return self.log.rows()

    def commit(self, agent: QLearner) -> None:
        """Save the table with the whole training log (``save_training``)."""
        save_training(self.out, agent, self.rows())

    def __call__(self, record, agent: QLearner) -> bool | None:
        """Called by ``train`` after it appended ``record`` to ``self.history``."""
        testing = self.keeper.seconds if self.keeper is not None else 0.0  # not training
        self.log.seconds.append(self.seconds_before + time.perf_counter() - self.started - testing)
        self.budget.spend(record.length)
        self.done += 1
        if self.progress is not None:
            self.window.append(record.total_reward)
            mean = sum(self.window) / len(self.window)
            self.progress.update(self.done, f"mean reward(100) {mean:.1f} eps {record.epsilon:.4f}")
        if self.keeper is not None:
            self.keeper.after(agent, self.commit)
        if self.save_every and self.done % self.save_every == 0:
            save_training(self.out, agent, self.rows())
        if self.budget.reached:
            return True
        if self.stop is not None and self.stop.requested:
            return True
        return None


INFO_KEYS = ("laps", "checkpoints", "distance", "progress", "crashed")


def episode_row(record) -> dict[str, Any]:
    """One CSV row of an episode: return, length, end, schedules and the env's lap info
    (``EpisodeRecord.to_row`` with ``INFO_KEYS``)."""
    return record.to_row(INFO_KEYS)


class RotatingEnv:
    """Several ``RaceEnv`` s as one env: each ``reset`` starts the next episode on the next
    track in turn (episode ``e`` on ``envs[e % len(envs)]``): training on a rotating list of
    tracks."""

    def __init__(self, envs: list[RaceEnv]):
        self.envs, self.index = envs, -1
        self.action_space = envs[0].action_space
        self.observation_space = envs[0].observation_space

    @property
    def current(self) -> RaceEnv:
        return self.envs[self.index % len(self.envs)]

    def reset(self, *, seed=None, options=None):
        self.index += 1
        return self.current.reset(seed=seed, options=options)

    def step(self, action):
        return self.current.step(action)


def run_qlearning(
    track: Track | list[Track],
    out: Path,
    *,
    cfg: QConfig,
    step_budget: int | None = None,
    resume: bool = False,
    save_every: int = SAVE_EVERY,
    progress: bool = True,
    test_jitter: float = TEST_JITTER,
    reward: str = "study",
    curve: CurvePlan | None = None,
    state: RadarState | None = None,
    actions: tuple[Action, ...] = STUDY_ACTIONS,
    draw_figures: bool = True,
) -> dict[str, Any]:
    """Train and test the study's Q-learner on ``track``; all files go to ``out``. The run's
    seed is ``cfg.seed`` (the learner's random stream and the first training episode's).

    The car drives ``actions`` (the study's six by default; ``curve`` drives the same), the
    table has one column per action.

    ``state`` is how radar readings become table states: the study's (``RadarState()``, 11
    buckets of 20 px per radar) unless given.

    With ``curve`` (``study.anytime``), training stops at the first episode boundary at or
    after each of its budget points to score the greedy table on the validation poses (the best
    one is kept as ``qtable_best.npz``) and to test both readings into ``curve.csv``.

    ``reward`` names the training reward (``sim.rewards.REWARDS``: the study's by default,
    ``"progress"`` for signed centre-line progress with a -1000 crash).

    The inference episodes (the study's 100) drive the greedy policy from the start pose and
    then from start poses jittered by up to ``test_jitter`` px and 15 degrees
    (``study.evaluate``): from one pose, a greedy table in a deterministic simulator would
    repeat one drive 100 times.

    ``draw_figures`` false leaves out the two figures; every other file is the same.
    """
    tracks = list(track) if isinstance(track, list | tuple) else [track]
    actions = tuple(actions)
    if curve is not None and curve.actions != actions:
        raise ValueError("the budget-point plan drives other actions than the run")
    envs = [RaceEnv(t, actions=actions, max_steps=cfg.max_steps, reward=reward) for t in tracks]
    env = envs[0] if len(envs) == 1 else RotatingEnv(envs)
    state = STUDY_STATE if state is None else state
    state_of = state.discretizer()  # 11 buckets of 20 px over [0, 220] for the study
    agent, previous = start_learner(out, cfg, resume, state, actions)
    if isinstance(env, RotatingEnv):  # the next episode drives on the track it would have
        env.index = agent.episodes_trained - 1
    remaining = cfg.train_episodes - agent.episodes_trained
    log = TrainingLog(out, cfg.train_episodes, save_every, step_budget, progress, previous)
    if log.budget.reached:
        remaining = 0  # saved after the episode that spent the budget: nothing is left to train
    if curve is not None:
        log.keeper = BestTable(out, curve, state_of, agent)
    if remaining > 0:
        # Ctrl-C ends the episode being driven, then the run saves and stops: a table saved
        # mid-episode would hold updates that a resumed run makes again (a second Ctrl-C
        # stops at once and keeps the last periodic save)
        with stop_at_boundary(f"stopping after this episode, then saving to {out} "
                              "(Ctrl-C again to stop now)") as stop:  # fmt: skip
            log.stop = stop
            first_seed = None if agent.episodes_trained else cfg.seed
            train(env, agent, remaining, state_of=state_of, callback=log, seed=first_seed,
                  history=log.history)  # fmt: skip
        save_training(out, agent, log.rows())
        if stop.requested:
            raise KeyboardInterrupt
    if log.keeper is not None:  # points the run ended before: its final agents there
        log.keeper.after(agent, log.commit, final=True)
    return finish_qlearning(out, agent, cfg, tracks[0], log.log, test_jitter, reward,
                            log.keeper, actions, draw_figures)  # fmt: skip


def start_learner(
    out: Path,
    cfg: QConfig,
    resume: bool,
    state: RadarState | None = None,
    actions: tuple[Action, ...] = STUDY_ACTIONS,
) -> tuple[QLearner, list]:
    """The run's learner (the saved one when resuming, else a fresh one for ``cfg.seed`` whose
    table is over ``state``, the study's radar state by default, and ``actions``, whose
    name is recorded in its metadata: ``study.agents.ACTION_SET_KEY``) and the training rows
    logged so far; writes ``qconfig.json``."""
    from study.agents import ACTION_SET_KEY

    state = STUDY_STATE if state is None else state
    saved = out / "qtable.npz"
    previous: list[dict] = []
    if resume and saved.is_file():
        agent = QLearner.load(saved)
        check_belongs(agent, cfg, saved, state, actions)
        previous = _read_rows(out, agent.episodes_trained)
    else:
        names = [a.name for a in actions]
        agent = cfg.make_learner(len(names), names, cfg.seed, discretizer=state.discretizer())
        agent.metadata["radar_state"] = state.to_dict()
        if action_set_name(actions) is not None:
            agent.metadata[ACTION_SET_KEY] = action_set_name(actions)
    write_json(out / "qconfig.json", cfg.to_dict())
    return agent, previous


RUN_IDENTITY = (
    "seed", "max_steps", "epsilon_start", "epsilon_end", "alpha_start", "alpha_end", "gamma",
    "decay", "decay_steps", "initial_value", *STATE_FIELDS,
)  # fmt: skip
"""The fields a resumed run keeps: the QConfig's (the episode counts, and with them
``decay_fraction``, may grow on resume; see ``resumed_qconfig``) and the radar state's
(``study.q_state.STATE_FIELDS``: ``n_radars``, ``radar_low``, ``radar_high``, ``buckets``).
A field a table's recorded qconfig lacks (a table older than the field) counts as its
default; the radar state is the table's ``radar_state``, or for a table written before it left
QConfig, the radar fields of its recorded qconfig (``study.q_state.recorded_state``)."""


def check_belongs(
    agent: QLearner, cfg: QConfig, path: Path, state: RadarState | None = None,
    actions: tuple[Action, ...] = STUDY_ACTIONS,
) -> None:  # fmt: skip
    """Refuse a Q-table that was not trained by the run being resumed: its shape, actions and
    the settings recorded in it must be the run's (``qconfig.json``, as ``cfg``, the radar
    ``state``, the study's by default, and ``actions``, the study's six by default).

    Raises:
        RunFolderError: naming ``path`` and the first field that differs.
    """
    state = STUDY_STATE if state is None else state
    names = [a.name for a in actions]
    recorded = (agent.metadata or {}).get("qconfig")
    found = [
        ("state_shape", tuple(agent.q.shape[:-1]), state.state_shape),
        ("n_actions", agent.q.shape[-1], len(names)),
        ("action_names", list(agent.action_names or []), names),
        ("recorded qconfig", "present" if isinstance(recorded, dict) else "absent", "present"),
    ]
    if isinstance(recorded, dict):
        try:
            table_state = recorded_state(agent.metadata).to_dict()
        except ValueError as exc:  # a malformed recorded radar state
            raise RunFolderError(f"{path}: not a table of this run: {exc}") from exc
        table_settings = {**QConfig().to_dict(), **recorded, **table_state}
        run_settings = {**cfg.to_dict(), **state.to_dict()}
        found += [(key, table_settings[key], run_settings[key]) for key in RUN_IDENTITY]
    for field, theirs, ours in found:
        if theirs != ours:
            raise RunFolderError(
                f"{path}: not a table of this run: its {field} is {theirs!r}, the run's "
                f"{'radar state' if field in STATE_FIELDS else 'qconfig.json'} says {ours!r}"
            )


def save_training(out: Path, agent: QLearner, rows: list[dict]) -> None:
    """The training log and the table, each written atomically: ``train.json``, ``train.csv``,
    then ``qtable.npz``, whose episode count says how many rows a resumed run keeps (so a kill
    between two of these writes leaves a folder that resumes right). Called at episode
    boundaries only."""
    write_json(out / "train.json", rows)
    # the CSV leaves out wall time, so the same seed gives the same file, byte for byte
    write_csv(out / "train.csv", [without(r, "seconds") for r in rows])
    agent.save(out / "qtable.npz")
    (out / PARTIAL_ROWS).unlink(missing_ok=True)


def finish_qlearning(
    out: Path, agent: QLearner, cfg: QConfig, track: Track, log: EpisodeLog,
    test_jitter: float, reward: str, keeper: BestTable | None = None,
    actions: tuple[Action, ...] = STUDY_ACTIONS, draw_figures: bool = True,
) -> dict[str, Any]:  # fmt: skip
    """The greedy test drives (on ``actions``), the study's two figures (unless not
    ``draw_figures``) and ``summary.json`` of a run trained as ``log`` holds (with ``keeper``,
    also the best-validated table's score and when it was taken)."""
    rows = log.rows()
    test_rows = greedy_test_rows(agent, cfg, track, jitter=test_jitter, reward=reward,
                                 actions=actions)  # fmt: skip
    write_csv(out / "test.csv", test_rows)
    if draw_figures:  # the study's two figures, drawn by qlearn.plots from its Histories
        test = History(returns=[r["return"] for r in test_rows])
        plots.plot_training(log.history, out / "train_reward.png",
                            title=f"Q-learning on {track.name}")  # fmt: skip
        plots.plot_inference(test, out / "test_reward.png", title=f"Inference on {track.name}")
    summary = {
        "episodes": len(log),
        "env_steps": log.env_steps,
        "train_seconds": log.last_seconds,
        "first_lap_env_steps": first_lap(rows),
        "first_lap_seconds": first_lap(rows, "seconds"),
        "test_mean_return": sum(r["return"] for r in test_rows) / max(1, len(test_rows)),
        "test_mean_laps": sum(r["laps"] for r in test_rows) / max(1, len(test_rows)),
        "test_success_rate": sum(r["success"] for r in test_rows) / max(1, len(test_rows)),
        "test_mean_score": sum(r["score"] for r in test_rows) / max(1, len(test_rows)),
        "visited_states": int((abs(agent.q).sum(axis=-1) > 0).sum()),
    }
    if keeper is not None:
        summary["final_validation_score"] = keeper.best_score
        summary["final_env_steps"] = keeper.best_steps
    write_json(out / "summary.json", summary)
    return summary


def greedy_test_rows(
    agent: QLearner, cfg: QConfig, track: Track, jitter: float, reward: str = "study",
    actions: tuple[Action, ...] = STUDY_ACTIONS,
) -> list[dict]:  # fmt: skip
    """The greedy policy's test drives on ``actions`` (the task of ``study.measures``:
    ``DEFAULT_LAPS`` laps), one row per episode, with the training CSV's columns and the test
    measures."""
    from study.agents import q_agent
    from study.evaluate import as_rows, run_episodes

    greedy = q_agent(agent, actions=actions)
    results = run_episodes(
        greedy, track, cfg.test_episodes, jitter=jitter, seed=cfg.seed, reward=reward
    )
    rows = as_rows(results)
    for row in rows:
        row["return"] = row.pop("total_reward")
        row["length"] = row["steps"]
    return rows


def without(row: dict, key: str) -> dict:
    return {k: v for k, v in row.items() if k != key}


def first_lap(rows: list[dict], measure: str = "env_steps"):
    """Env steps (or, with ``measure="seconds"``, training seconds) until the end of the first
    episode that completed a lap; None if none did."""
    spent = 0
    for r in rows:
        spent += r["length"]
        if (r.get("laps") or 0) > 0:
            return spent if measure == "env_steps" else r.get("seconds")
    return None


PARTIAL_ROWS = "train.jsonl"
"""The training log of a batch run still training (``train_q_batch``'s periodic saves append
to it; the final save replaces it by ``train.json``)."""


def _read_rows(out: Path, needed: int) -> list[dict]:
    """The first ``needed`` training rows logged in run folder ``out``: from ``train.json``, or
    from the partial log of a batch run that stopped before its final save (its complete
    lines), whichever holds them (else the longer)."""
    import json

    path = out / "train.json"
    rows = json.loads(path.read_text()) if path.is_file() else []
    partial = out / PARTIAL_ROWS
    if len(rows) < needed and partial.is_file():
        logged = []
        for line in partial.read_text(encoding="utf-8").splitlines():
            try:
                logged.append(json.loads(line))
            except json.JSONDecodeError:
                break  # a line cut short by a crash: the table's episode count trims it anyway
        rows = max(rows, logged, key=len)
    return rows[:needed]
