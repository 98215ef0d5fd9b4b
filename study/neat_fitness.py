"""NEAT drives the car: a whole population on ``sim.BatchRace``, networks from ``BatchNetwork``.

Each generation, every genome gets one car; all cars start together from the track's start pose
and drive until they crash or ``max_steps`` pass. At every step each network reads its car's five
radars and the car takes the action of the network's largest output (argmax, as in the pygame
tutorial the study's simulator comes from): output i is action i of the car's action set
(``NeatDriver.actions``, the study's six by default), so a network has one output per action.

Inputs: the radar distance in px divided by 30 and truncated, ``int(d / 30)`` (0..10), the
tutorial's encoding.

Fitness (pluggable, ``FITNESS_FUNCTIONS``):

* ``study``, the study's eq. (2), multiplies distance and speed and scales by 10^-6. We read
  it, as the tutorial's loop does with its own reward, as a per-step increment added while the
  car is alive: fitness += distance_so_far * speed * 1e-6. A generation ends when every car has
  crashed or ``max_steps`` have passed. Its ceiling (``fitness_ceiling``), a car that never
  crashes and speeds up from the first step, is reached by any car that survives the whole
  generation at top speed, however it drives: circling pays as much as lapping.
* ``progress``: the car's signed centre-line progress in laps (``sim.laps``; backwards counts
  against it, circling earns nothing), plus a bonus for finishing the generation's ``laps``
  early: ``1 - finish_step / max_steps``. A generation ends when every car has crashed or
  finished its laps (or at ``max_steps``).
* ``distance``: the distance covered, in units of 1000 px (a simple alternative).

Implements: the study, NEAT "Fitness" eq. (2) and the NEAT evaluation loop.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from neatlite.nn import BatchNetwork
from neatlite.nn.decode import decode_genome
from sim import MAX_STEPS, STUDY_ACTIONS, Action, BatchRace
from sim.env_checks import as_track
from study import neat_drive_kernel
from study.presets import DEFAULT_LAPS

INPUT_SCALE = 30.0


def network_inputs(obs: np.ndarray) -> np.ndarray:
    """The tutorial's radar encoding: ``int(d / 30)``, so 0..10 for a 300 px radar."""
    return np.floor(obs / INPUT_SCALE)


def input_levels(radar_range: int) -> int:
    """How many values ``network_inputs`` gives one radar: 0 .. ``radar_range // 30``."""
    return int(radar_range // INPUT_SCALE) + 1


def study_fitness(distance: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """Per-step fitness increment of the study's eq. (2): distance x speed x 10^-6."""
    return distance * speed * 1e-6


def distance_fitness(distance: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """An alternative: the distance covered this step, in units of 1000 px."""
    return speed / 1000.0


def progress_fitness(distance: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """Placeholder increment of the ``progress`` fitness, which is computed once per generation
    from the cars' progress and finish steps (``NeatDriver.drive``), not summed per step."""
    return np.zeros_like(distance)


FITNESS_FUNCTIONS: dict[str, Callable[[np.ndarray, np.ndarray], np.ndarray]] = {
    "study": study_fitness,
    "distance": distance_fitness,
    "progress": progress_fitness,
}


def fitness_ceiling(name: str, max_steps: int, params=None, laps: int = DEFAULT_LAPS) -> float:
    """The most fitness one generation can give: a car that never crashes and speeds up from
    its first step (``study``, ``distance``), or that drives ``laps`` laps at once (``progress``:
    ``laps`` plus a bonus below 1)."""
    from sim.car import CarParams

    if name == "progress":
        return laps + 1.0
    p = params or CarParams()
    increment = fitness_function(name)
    speed, distance, total = p.start_speed, 0.0, 0.0
    for _ in range(max_steps):
        speed = min(speed + p.speed_step, p.max_speed)
        distance += speed
        total += float(increment(np.array([distance]), np.array([speed]))[0])
    return total


def fitness_function(name: str) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """The per-step fitness increment called ``name`` in ``FITNESS_FUNCTIONS``.

    Raises:
        ValueError: ``name`` is not a known fitness (the message lists the known ones).
    """
    if name not in FITNESS_FUNCTIONS:
        raise ValueError(f"unknown fitness {name!r}; known: {', '.join(FITNESS_FUNCTIONS)}")
    return FITNESS_FUNCTIONS[name]


@dataclass
class GenerationDrive:
    """What one generation's drive measured."""

    env_steps: int
    max_laps: int
    first_lap_step: int | None  # env steps into this generation when a car first lapped
    best_distance: float
    steps: int
    best_progress: float = 0.0  # the most signed centre-line progress of a car, px
    finished: int = 0  # cars that finished their laps


@dataclass
class NeatDriver:
    """The NEAT fitness function for one track (or a rotating list of tracks), in
    neat-python's ``eval_genomes`` form.

    Call it as ``driver(genomes, config)``; it sets every ``genome.fitness`` and appends a
    ``GenerationDrive`` to ``self.generations``. With several tracks, generation ``g`` drives
    on ``tracks[g % len(tracks)]``. With ``step_allowance`` set, the drive also stops (for all
    cars at the same step) once that many environment steps are spent, so that a step budget is
    kept to within one step of the population.

    ``laps`` is what a car must finish with the ``progress`` fitness (the generation ends for a
    car when it has); the study's fitness drives every car until it crashes or ``max_steps``.

    With ``start_jitter`` (px), every car of generation ``g`` starts from one pose jittered as
    test starts are (``study.evaluate.jittered_poses``, seed ``seed + g``), a new one each
    generation: a champion must then drive well from more than one pose, instead of learning
    one trajectory by heart. 0 keeps the track's start pose, as the study does.

    ``actions`` is the car's action set: a network's output i is its action i.

    ``compiled``: run the steps whose actions are known in one compiled loop
    (``study.neat_drive_kernel``; the same fitness and drive, bit for bit). None (the default)
    uses it when numba is there; False keeps the Python loop, the reference.
    """

    track: object
    max_steps: int = MAX_STEPS
    fitness: str = "study"
    step_allowance: int | None = None
    laps: int = DEFAULT_LAPS
    start_jitter: float = 0.0
    seed: int = 0
    actions: tuple[Action, ...] = STUDY_ACTIONS
    compiled: bool | None = None
    generations: list[GenerationDrive] = field(default_factory=list)
    _envs: list[BatchRace] = field(default_factory=list, repr=False)  # by car count and track
    _memo: np.ndarray | None = field(default=None, repr=False)  # reused by each generation

    def __post_init__(self) -> None:
        fitness_function(self.fitness)
        self.tracks = list(self.track) if isinstance(self.track, list | tuple) else [self.track]

    def env(self, n_cars: int, track=None) -> BatchRace:
        """The ``BatchRace`` of ``n_cars`` cars on ``track`` (a Track or a map's name; the
        first track by default), built on first use and kept.

        A kept env is found again by its track's identity (``env.track is track``): the env
        holds its track, so the object stays alive and no other track can be mistaken for it,
        as one could under a key of ``id(track)``, which Python reuses once an object is gone.
        """
        track = as_track(self.tracks[0] if track is None else track)
        for env in self._envs:
            if env.n_cars == n_cars and env.track is track:
                return env
        max_laps = self.laps if self.fitness == "progress" else None
        env = BatchRace(track, n_cars, actions=self.actions, max_steps=self.max_steps,
                        max_laps=max_laps)  # fmt: skip
        self._envs.append(env)
        return env

    def __call__(self, genomes, config) -> None:
        fitness, drive = self.drive(genomes, config)
        for (_, genome), value in zip(genomes, fitness.tolist()):
            genome.fitness = value
        self.generations.append(drive)

    def drive(self, genomes, config) -> tuple[np.ndarray, GenerationDrive]:
        """Drive one car per genome until every car has stopped or time runs out.

        Only the running cars are stepped (``BatchRace.step_running``) and only their
        networks evaluated (``LiveNetworks``); a car's fitness and drive are exactly those
        of stepping the whole population every step.
        """
        increment = fitness_function(self.fitness)
        g = len(self.generations)
        env = self.env(len(genomes), self.tracks[g % len(self.tracks)])
        levels = input_levels(env.params.radar_range)
        networks = LiveNetworks(genomes, config, levels=levels, memo=self._memo)
        self._memo = networks.memo
        options = None
        if self.start_jitter > 0:
            from study.evaluate import jittered_poses

            pose = jittered_poses(env.course, 2, self.start_jitter, self.seed + g)[1]
            options = {"poses": np.tile(pose, (len(genomes), 1))}
        env.reset(options=options)
        fitness = np.zeros(len(genomes))
        finish_step = np.full(len(genomes), -1)
        env_steps, first_lap, t = 0, None, 0
        allowance = self.step_allowance
        running = env.running_index
        kernel = self._kernel(env, networks, fitness, finish_step)
        while t < self.max_steps and running.size:
            if allowance is not None and env_steps >= allowance:
                break
            if kernel is not None:  # the steps whose actions are all known, compiled
                t, env_steps, first_lap = kernel.run(t, running, env_steps, first_lap)
                running = env.running_index
                if kernel.status == neat_drive_kernel.UNKNOWN:
                    networks.actions(running, env.radars)  # computes and keeps the new ones
                if kernel.status != neat_drive_kernel.OFF_TABLE:
                    continue  # the kernel takes the step (or the loop's tests end it)
            env.step_running(networks.actions(running, env.radars))
            env_steps += running.size
            fitness[running] += increment(env.distance[running], env.speed[running])
            t += 1
            if first_lap is None and env.laps_gained:
                first_lap = env_steps
            if env.running_index is not running:  # some cars stopped
                finish_step[running[env.finished[running]]] = t
                running = env.running_index
        if self.fitness == "progress":
            early = np.where(finish_step >= 0, 1.0 - finish_step / self.max_steps, 0.0)
            fitness = env.progress / env.course.lap_length + early
        drive = GenerationDrive(
            env_steps=env_steps,
            max_laps=int(env.laps.max()),
            first_lap_step=first_lap,
            best_distance=float(env.distance.max()),
            steps=t,
            best_progress=float(env.progress.max()),
            finished=int(env.finished.sum()),
        )
        return fitness, drive

    def _kernel(self, env: BatchRace, networks: LiveNetworks, fitness, finish_step):
        """The compiled loop for this generation's drive, or None for the Python loop alone
        (``compiled`` False, numba or the compiled env missing, or no memo)."""
        use = neat_drive_kernel.AVAILABLE if self.compiled is None else self.compiled
        if not (use and env.compiled and networks.memo is not None):
            return None
        return KnownSteps(env, networks, self.fitness, self.max_steps, self.step_allowance,
                          fitness, finish_step)  # fmt: skip


class KnownSteps:
    """One generation's calls of ``study.neat_drive_kernel.drive_known``: its fixed arguments,
    its books, and the hand-over of the clock and the running cars to the ``BatchRace``."""

    def __init__(self, env, networks, fitness_name, max_steps, allowance, fitness, finish_step):
        self.env, self.networks = env, networks
        levels = input_levels(env.params.radar_range)
        n_cars = env.n_cars
        self.running = np.empty(n_cars, dtype=np.int64)
        self.actions = np.empty(n_cars, dtype=np.int64)
        self.books = np.zeros(5, dtype=np.int64)
        self.fixed = (
            int(max_steps),
            -1 if allowance is None else int(allowance),
            networks.memo,
            networks.combinations,
            neat_drive_kernel.level_table(network_inputs, env.params.radar_range),
            levels ** np.arange(networks.num_inputs, dtype=np.int64),
            fitness,
            neat_drive_kernel.FITNESS_IDS[fitness_name],
            finish_step,
        )
        self.status = neat_drive_kernel.DONE

    def run(self, t: int, running: np.ndarray, env_steps: int, first_lap: int | None):
        """Run the known steps from step ``t`` with the cars ``running``; returns the new
        ``t``, ``env_steps`` and ``first_lap`` (``status`` says why the kernel stopped)."""
        k = neat_drive_kernel
        books, n = self.books, running.size
        books[k.T], books[k.N_RUNNING], books[k.ENV_STEPS] = t, n, env_steps
        books[k.FIRST_LAP], books[k.LAPS_GAINED] = -1 if first_lap is None else first_lap, 0
        self.running[:n] = running
        self.status = k.drive_known(books, self.running, self.actions, *self.fixed,
                                    self.env.kernel_arguments())  # fmt: skip
        stepped = books[k.T] > t
        if stepped:
            still = self.running[: books[k.N_RUNNING]]
            self.env.kernel_stepped(int(books[k.T]), still, int(books[k.LAPS_GAINED]))
        lap = int(books[k.FIRST_LAP])
        return int(books[k.T]), int(books[k.ENV_STEPS]), None if lap < 0 else lap


class LiveNetworks:
    """The population's networks, evaluated for the cars still driving, each input seen once.

    * Genomes are decoded once; the batch is packed for all of them, then packed again for the
      running cars only each time a fifth of the rows it holds belong to cars that have stopped
      (a NEAT generation loses most of its cars in its first steps; a packing costs about as
      much as 100 steps of the rows it drops).
    * A network is a pure function of its inputs, and the inputs are whole numbers
      (``network_inputs``: 11 levels per radar, 11^5 combinations): each network's action for
      each input it has met is kept (``memo``, one byte per genome and combination, when that
      fits in ``MEMO_BYTES``). A step whose running cars all meet known inputs needs no network
      at all; a car driving laps meets the same inputs lap after lap.

    Either way each network computes exactly what it computes in the whole population's
    batch: rows never mix, and a kept action is the one the network computed.
    """

    REPACK_AT = 0.8
    """Pack again when the running cars are at most this fraction of the batch's rows."""
    MEMO_BYTES = 64 * 2**20
    """The most memory the kept actions may take (200 genomes x 11^5 inputs: 32 MB)."""

    def __init__(self, genomes, config, levels: int = 11, memo: np.ndarray | None = None):
        """``memo``: an earlier generation's memo to reuse (cleared), if it has the size."""
        gc = config.genome_config
        self.plans = [decode_genome(g, gc.input_keys, gc.output_keys) for g in _genomes(genomes)]
        self.num_inputs, self.num_outputs = len(gc.input_keys), len(gc.output_keys)
        self.combinations = levels**self.num_inputs
        self._code = float(levels) ** np.arange(self.num_inputs)  # exact for small whole numbers
        size = len(self.plans) * self.combinations
        self.memo = None
        if size <= self.MEMO_BYTES and self.num_outputs < 128:
            self.memo = memo if memo is not None and memo.size == size else np.empty(size, np.int8)
            self.memo.fill(-1)  # -1: not met yet
        self._pack(np.arange(len(self.plans)))

    def _pack(self, rows: np.ndarray) -> None:
        self.rows = rows
        self.batch = BatchNetwork([self.plans[i] for i in rows], self.num_inputs,
                                  self.num_outputs)  # fmt: skip
        self._first = rows * self.combinations  # each row's first entry in the memo
        self._for, self._pick = rows, slice(None)

    def actions(self, running: np.ndarray, radars: np.ndarray) -> np.ndarray:
        """The argmax action of the networks of cars ``running`` (ascending indices, a subset
        of the rows) from every car's radars ``radars`` (n_cars, 5)."""
        if running.size <= self.REPACK_AT * self.rows.size:
            self._pack(running)
        if running is not self._for:  # cars stopped since the last call: find the others' rows
            self._for = running
            self._pick = np.searchsorted(self.rows, running)
        inputs = network_inputs(radars[self.rows])
        if self.memo is None:
            return self._evaluate(inputs)[self._pick]
        entry = self._first + (inputs @ self._code).astype(np.intp)
        known = self.memo[entry]
        if np.count_nonzero(known[self._pick] < 0):
            known = self._evaluate(inputs)
            self.memo[entry] = known
        return known[self._pick].astype(np.intp)

    def _evaluate(self, inputs: np.ndarray) -> np.ndarray:
        """Every row's argmax action for ``inputs`` (one row per batch row)."""
        return np.argmax(self.batch.activate(inputs), axis=1)


def _genomes(genomes) -> list:
    items = list(genomes.values()) if isinstance(genomes, dict) else list(genomes)
    return [item[1] if isinstance(item, tuple) else item for item in items]


def genome_policy(genome, config):
    """A one-car policy ``obs -> action`` from a genome (for testing and playing)."""
    act_batch = genome_batch_policy(genome, config)

    def act(obs: np.ndarray) -> int:
        return int(act_batch(np.asarray(obs)[None, :])[0])

    return act


def genome_batch_policy(genome, config):
    """A policy ``obs (n, 5) -> actions (n,)`` driving n cars with one genome's network."""
    networks: dict[int, BatchNetwork] = {}

    def act(obs: np.ndarray) -> np.ndarray:
        n = len(obs)
        if n not in networks:
            networks[n] = BatchNetwork.create([genome] * n, config)
        return np.argmax(networks[n].activate(network_inputs(obs)), axis=1)

    return act
