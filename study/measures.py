"""What a test drive is worth: the task "drive L laps as fast as you can" and its measures.

A test episode starts the car on a track (from the start pose or a jittered one) and asks it to
drive ``laps`` laps (3 by default). It ends when the car has finished them (success), when it
crashes, or at the time limit, ``TIME_LIMIT_FACTOR`` times the ceiling's time (so a car at the
minimum speed, half the top speed, still has time to finish). Per episode:

* **success**: all ``laps`` laps, no crash;
* **lap times**, in steps (``lap_time`` is the mean of the laps finished);
* **progress fraction**: signed centre-line progress over the L-lap distance (negative when the
  car drove backwards);
* **score**: the average progress per step relative to the map's *ceiling*, the centre line
  driven at top speed. A car that finishes scores ``ceiling time / its time``; a car that
  crashes or runs out of time is charged the whole time limit (it stands where it stopped), so
  ``score = progress / (top speed x steps charged)``. Only a perfect drive reaches 1 (a racing
  line that cuts corners can edge past it: progress is measured along the centre line).

The yardstick is the hand-written wall follower (``sim.baselines.follow_walls``) driven the same
way: any learner should beat a rule of four lines.

Implements: our task and measures (the study counts laps and checkpoints in a fixed 2000 steps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sim.course import Course
from study.presets import DEFAULT_LAPS

TIME_LIMIT_FACTOR = 3.0
"""A test episode's time limit, in units of the ceiling's time for its laps."""


def time_limit(course: Course, laps: int = DEFAULT_LAPS, factor: float = TIME_LIMIT_FACTOR) -> int:
    """Steps a test episode of ``laps`` laps may take on ``course``."""
    return max(1, math.ceil(factor * course.ceiling_steps(laps)))


@dataclass
class EpisodeResult:
    """One test drive, with everything needed to recompute any statistic."""

    success: bool
    crashed: bool
    laps: int
    checkpoints: int
    steps: int
    distance: float
    progress: float  #: signed centre-line progress, px
    progress_fraction: float  #: progress / (laps asked x lap length)
    score: float  #: progress per step charged, relative to the top speed
    lap_times: list[int] = field(default_factory=list)
    total_reward: float = 0.0
    pose: tuple[float, float, float] | None = None

    @property
    def lap_time(self) -> float | None:
        """Mean steps per finished lap (None if no lap was finished)."""
        return sum(self.lap_times) / len(self.lap_times) if self.lap_times else None


def episode_result(info: dict, course: Course, laps: int, limit: int, **extra) -> EpisodeResult:
    """The measures of an episode that ended with ``info`` (a ``RaceEnv`` info dict)."""
    success = info["laps"] >= laps and not info["crashed"]
    charged = info["steps"] if success else limit
    progress = float(info["progress"])
    return EpisodeResult(
        success=bool(success),
        crashed=bool(info["crashed"]),
        laps=int(info["laps"]),
        checkpoints=int(info["checkpoints"]),
        steps=int(info["steps"]),
        distance=float(info["distance"]),
        progress=progress,
        progress_fraction=progress / (laps * course.lap_length),
        score=progress / (course.params.max_speed * charged),
        lap_times=[int(t) for t in info.get("lap_times", [])],
        **extra,
    )


def summarize(results: list[EpisodeResult]) -> dict[str, float | int | None]:
    """Means over test episodes: success rate, score, lap time, progress fraction, laps,
    crash rate, distance and return (lap time over the episodes that finished a lap)."""
    n = max(1, len(results))
    lap_times = [r.lap_time for r in results if r.lap_time is not None]
    return {
        "episodes": len(results),
        "success_rate": sum(r.success for r in results) / n,
        "mean_score": sum(r.score for r in results) / n,
        "mean_lap_time": sum(lap_times) / len(lap_times) if lap_times else None,
        "mean_progress_fraction": sum(r.progress_fraction for r in results) / n,
        "mean_laps": sum(r.laps for r in results) / n,
        "crash_rate": sum(r.crashed for r in results) / n,
        "mean_distance": sum(r.distance for r in results) / n,
        "mean_return": sum(r.total_reward for r in results) / n,
    }
