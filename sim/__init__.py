"""The track simulator shared by both learners (the study's "Simulator" and "Car Configuration").

Public names: ``list_tracks``, ``load_track``, ``Track``, ``TRACK_SETS`` / ``track_sets``,
``RaceEnv`` (one car, Gymnasium API shape), ``BatchRace`` (N cars stepped with numpy),
``make_gym_env`` (a real ``gymnasium.Env`` when gymnasium is installed), ``CarParams``,
``ACTIONS`` / ``STUDY_ACTIONS`` / ``THREE_ACTIONS`` / ``ACTION_SETS`` (the named sets),
``RadarTable``, ``TrackError`` / ``TrackProblem``, ``ActionError``.
"""

import os

os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")  # no banner on stdout

from sim.actions import ACTION_SETS, ACTIONS, STUDY_ACTIONS, THREE_ACTIONS, Action
from sim.batch import BatchRace
from sim.car import MAX_STEPS, RADAR_ANGLES, Car, CarParams
from sim.course import Course
from sim.env import RaceEnv
from sim.errors import ActionError, TrackError, TrackProblem
from sim.gym_adapter import make_gym_env, register_gym_env
from sim.radar import RadarTable
from sim.rewards import (
    flat_crash_reward,
    progress_reward,
    study_reward,
    tutorial_copy_reward,
)
from sim.track import TRACK_SETS, Checkpoint, Pose, Track, list_tracks, track_sets
from sim.track_loading import load_track

__all__ = [
    "ACTION_SETS",
    "ACTIONS",
    "RADAR_ANGLES",
    "STUDY_ACTIONS",
    "THREE_ACTIONS",
    "TRACK_SETS",
    "Action",
    "ActionError",
    "BatchRace",
    "Car",
    "CarParams",
    "Checkpoint",
    "Course",
    "Pose",
    "MAX_STEPS",
    "RaceEnv",
    "RadarTable",
    "Track",
    "TrackError",
    "TrackProblem",
    "list_tracks",
    "load_track",
    "make_gym_env",
    "register_gym_env",
    "flat_crash_reward",
    "progress_reward",
    "study_reward",
    "track_sets",
    "tutorial_copy_reward",
]
