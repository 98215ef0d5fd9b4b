"""The track simulator shared by both learners (see the study, "Simulator")."""

from sim.errors import ActionError, TrackError
from sim.track import Checkpoint, Pose, Track, list_tracks, load_track

__all__ = ["ActionError", "Checkpoint", "Pose", "Track", "TrackError", "list_tracks", "load_track"]
